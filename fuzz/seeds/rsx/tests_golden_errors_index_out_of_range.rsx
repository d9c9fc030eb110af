# Indexes out of range are run-time errors: lists (also from the end),
# strings, and assignment; the index must be an int.
let l = [1, 2, 3]
try print(l[3]) catch e; print(e) end
try print(l[-4]) catch e; print(e) end
try print("abc"[5]) catch e; print(e) end
try l[10] = 1 catch e; print(e) end
try print(l[1.0]) catch e; print(e) end
try print([][0]) catch e; print(e) end
print(l[-1])
print(l[len(l)])
