# break leaves the innermost loop, continue skips to its next iteration.
for i = 1 to 10 do
  if i % 2 == 0 then continue end
  if i > 7 then break end
  print(i)
end
let n = 0
while true do
  n = n + 1
  if n == 3 then break end
end
print(n)
for a = 1 to 3 do
  for b = 1 to 3 do
    if b == 2 then break end
    print(a, b)
  end
end
for c in "abc" do
  if c == "b" then continue end
  print(c)
end
