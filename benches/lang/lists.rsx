# Build, index and sum lists: 200 rounds of 10 000 items.
let total = 0
for round = 1 to 200 do
  let xs = []
  for i = 0 to 9999 do
    push(xs, i * 2)
  end
  for i = 0 to len(xs) - 1 do
    total = total + xs[i]
  end
end
print(total)
