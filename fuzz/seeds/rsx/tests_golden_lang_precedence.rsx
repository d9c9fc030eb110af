# Operator precedence, lowest to highest: or; and; not; comparisons;
# + -; * / // %; unary -; call, index, field. Binary operators group
# from the left; comparisons too (`a < b == c` is `(a < b) == c`).
print(2 + 3 * 4, (2 + 3) * 4, 10 - 4 - 3, 2 * 3 // 4, 100 // 10 // 5)
print(-2 * 3, -(2 * 3), - -4, 2 - -3)
print(1 + 2 < 4, 1 < 2 == true, 5 % 3 * 2)
print(not 1 == 2, not true and false, not (true and false))
print(true or false and false, (true or false) and false)
print(1 == 1 and 2 == 2 or 3 == 4)
let l = [[1, 2], [3, 4]]
let m = {a: [10, 20]}
print(-l[1][0], l[0][1] * 2, m.a[1] + 1, len(m.a) * 3)
