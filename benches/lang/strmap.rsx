# Counting 1 M string keys (1 000 distinct) in a map.
let counts = {}
for i = 1 to 1000000 do
  let k = "k" + str(i % 1000)
  if has(counts, k) then
    counts[k] = counts[k] + 1
  else
    counts[k] = 1
  end
end
print(len(counts), counts["k7"])
