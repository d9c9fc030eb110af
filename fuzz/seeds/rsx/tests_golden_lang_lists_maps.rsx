# Lists and maps are indexed from 0 (lists also from the end with negative
# indexes), shared by reference, and maps keep insertion order (assigning
# an existing key keeps its place).
let l = ["a", "b", "c"]
print(l[0], l[2], l[-1], l[-3], len(l))
let alias = l
alias[1] = "B"
print(l)
func add(list, v) push(list, v) end
add(l, "d")
print(l, len(alias))
let m = {z: 1, y: 2}
m.x = 3
m.z = 10
print(m, keys(m), len(m))
let shared = {count: 0}
let holder = [shared, shared]
holder[0].count = 5
print(holder[1].count)
print({"k": 1}["k"], [[1, 2], [3]][1][0])
