# remove(map, key) takes a key out of a map (the others keep their order)
# and returns its value; a missing key is an error, as reading it is. A
# `for ... in` over the map walks a snapshot, so it may remove keys.
let m = {a: 1, b: 2, c: 3, 4: "four"}
print(remove(m, "b"), m)
print(remove(m, 4), keys(m))
for k in m do remove(m, k) end
print(m, len(m))
try remove(m, "a") catch e print(e) end
try remove([1], 0) catch e print(e) end
try remove({}, [1]) catch e print(e) end
