# Count words in a map: 2 000 000 updates over 1 000 keys.
let names = []
for i = 0 to 999 do
  push(names, "k" + str(i))
end
let counts = {}
for round = 1 to 2000 do
  for name in names do
    if has(counts, name) then
      counts[name] = counts[name] + 1
    else
      counts[name] = 1
    end
  end
end
print(len(counts), counts["k7"])
