# Arithmetic: int op int stays int for + - * // %; `/` is always float;
# `//` and `%` floor (the result of % has the divisor's sign); an int
# mixed with a float gives a float; `+` joins strings and lists.
print(7 + 2, 7 - 2, 7 * 2, 7 / 2, 7 // 2, 7 % 2)
print(6 / 3, 1 / 4)
print(-7 // 2, 7 // -2, -7 % 2, 7 % -2, -7 % -2)
print(7.5 // 2, -7.5 // 2, 7.5 % 2, -7.5 % 2)
print(1 + 2.0, 3 * 0.5, 10 - 0.25)
print("ab" + "cd", [1] + [2, 3])
let l = [1]
let l2 = l + []
push(l2, 9)
print(l, l2)
print(9223372036854775807, -9223372036854775807 - 1)
