# keys: a map's keys in insertion order; has: key in a map, item in a
# list, substring in a string. Errors: wrong container types.
let m = {b: 1, a: 2, 3: "three", true: "t"}
print(keys(m), keys({}))
print(has(m, "a"), has(m, "z"), has(m, 3), has(m, true), has(m, [1]))
print(has([1, [2]], [2]), has([1], 2), has("robot", "bot"), has("robot", ""))
try keys([1]) catch e; print(e) end
try has(5, 1) catch e; print(e) end
try has("abc", 1) catch e; print(e) end
keys("abc")
