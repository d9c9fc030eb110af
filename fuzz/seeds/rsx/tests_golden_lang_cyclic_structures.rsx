# A list or map may contain itself: printing shows the place where it
# meets itself again as [...] or {...}, == and has compare such structures
# without endless recursion (the same shape is equal), and < refuses to
# order two different cyclic lists.
let l = [1]
push(l, l)
print(l[1][1][1][0], len(str(l)) > 0, l == l, has([l], l))
let a = []
push(a, a)
let b = []
push(b, b)
print(a == b, a == [a], a == [[a]], a == [])
let m = {name: "m"}
m.me = m
let n = {name: "m"}
n.me = n
print(m == n, m.me.me.name)
print(l, a, m)
let both = [l, l, m]
print(both)
let deep1 = []
let deep2 = []
for i = 1 to 1000 do deep1 = [deep1]; deep2 = [deep2] end
print(deep1 == deep2, deep1 < [deep2])
print(a <= a)
try print(a < b) catch e; print(e) end
