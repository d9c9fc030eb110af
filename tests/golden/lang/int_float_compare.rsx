# An int and a float compare exactly (as in Python and Lua 5.4): the int is
# not rounded to a float first, so equality is transitive.
let a = 9007199254740993
let b = 9007199254740992.0
let c = 9007199254740992
print(a == b, b == c, a == c)
print(a > b, a >= b, b < a, a != b)
let big = 9223372036854775807
print(big < 9223372036854775808.0, big == 9223372036854775808.0)
print(-9223372036854775808 == -9223372036854775808.0, -9223372036854775808 > -1.0e19)
print(3 < 3.5, -3 < -2.5, -3 > -3.5, 1 == 1.0, 2 <= 2.0)
print([a] == [b], [c] == [b], [a] > [b])
let n = 0
for x in [b, 9007199254740994.0] do
  if a < x then n = n + 1 end
end
print(n)
