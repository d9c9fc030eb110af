# Arithmetic in a loop: 30 M iterations with `%`.
let s = 0
for i = 1 to 30000000 do
  s = s + i % 7
end
print(s)
