# Lists and maps of any depth compare, order and print in full: nothing is
# cut off at a nesting depth (only a real cycle prints as [...]).
let a = []
let b = []
for i = 1 to 50000 do a = [a]; b = [b] end
print(a == b, a != b, a == [b], [a] == b)
let one = 1
let two = 2
for i = 1 to 50000 do one = [one]; two = [two] end
print(one < two, one <= two, two > one, one >= two, one < one)
try print(one < a) catch e; print(e) end
print(len(str(a)), len(str(one)), str(one) == str(two))
# Deeper than 64 levels: different values print differently.
let p = "x"
let q = "y"
for i = 1 to 70 do p = [p]; q = {k: q} end
print(str(p) == str([p]), p)
print(q)
let m = {}
let n = {}
for i = 1 to 50000 do m = {next: m, i: i}; n = {i: i, next: n} end
print(m == n, len(str(m)))
# Shared parts (each list holds the one below twice): 2^60 paths, compared
# and ordered in linear time.
let s = [1]
let t = [1]
for i = 1 to 60 do s = [s, s]; t = [t, t] end
print(s == t, [s, 1] < [t, 2], s <= t)
