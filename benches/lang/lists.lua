local total = 0
for round = 1, 200 do
  local xs = {}
  for i = 0, 9999 do
    xs[#xs + 1] = i * 2
  end
  for i = 1, #xs do
    total = total + xs[i]
  end
end
print(total)
