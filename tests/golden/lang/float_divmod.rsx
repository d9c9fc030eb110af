# Float `//` and `%` are Python's divmod: the remainder is exact with the
# divisor's sign (a zero one too), the quotient agrees with it, so
# (a // b) * b + a % b is a up to rounding.
print(1 // 0.1, 1 % 0.1)
print(-7 // 0.7, -7 % 0.7)
print(-7.5 // 1.5, -7.5 % 1.5, 7.5 // -1.5, 7.5 % -1.5)
print(7 // -2.0, 7 % -2.0, -7 // 2.0, -7 % 2.0)
print(5.5 // float("inf"), -5.5 // float("inf"), 5.5 % float("inf"), -5.5 % float("inf"))
for p in [[1, 0.1], [-7, 0.7], [10.5, -3.25], [-1.0e-20, 3.0], [123456.789, 0.001]] do
  let a = p[0]
  let b = p[1]
  let back = (a // b) * b + a % b
  print(abs(back - a) <= 1.0e-9 * max(1, abs(a)), abs(a % b) < abs(b))
end
