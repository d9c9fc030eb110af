# random stays within its inclusive bounds and reaches both of them;
# random(a, a) is a. Errors: a > b, non-int bounds. (Default seed 0.)
let seen = {}
for i = 1 to 2000 do
  let r = random(-2, 2)
  assert(r >= -2 and r <= 2, "out of range: " + str(r))
  seen[r] = true
end
print(len(seen), has(seen, -2), has(seen, 2))
print(random(5, 5))
let big = random(-9223372036854775807 - 1, 9223372036854775807)
print(type(big))
try random(5, 1) catch e; print(e) end
try random(1.5, 2) catch e; print(e) end
random(2, 1)
