# The smallest int, -9223372036854775808, is a literal like any other (a
# minus right before the digits 9223372036854775808, which alone are too
# large), and it is -2^63 as a float: int, round, floor and ceil of that
# float give it back. 2^63 as a float is one past the largest int.
let m = -9223372036854775808
print(m, type(m), m == -9223372036854775807 - 1, - 9223372036854775808 < -9223372036854775807)
print([-9223372036854775808], {smallest: -9223372036854775808}, str(m) == "-9223372036854775808")
let f = float(m)
print(f, int(f) == m, round(f), floor(f), ceil(f), int("-9223372036854775808") == m)
print(int(-9223372036854775807.0 - 1024.0), int(9223372036854774784.0), round(9.2e18))
for v in [9223372036854775808.0, -9223372036854777856.0, 1e19] do
  try int(v) catch e; print(e) end
end
try print(-m) catch e; print(e) end
try print(--9223372036854775808) catch e; print(e) end
try print(m - 1) catch e; print(e) end
