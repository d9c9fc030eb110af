# A negative step counts down (inclusive); `step` is a keyword only in a for
# header, so it is also a usable variable name (see docs/language.md: `by -step`).
for i = 3 to 1 step -1 do print(i) end
for i = 10 to 0 step -4 do print(i) end
for i = 1 to 3 step -1 do print("never") end
let step = 250
for i = 500 to 0 step -step do print(i) end
move 3 by -step
print(pos(3))
