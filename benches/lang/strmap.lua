local counts = {}
local n = 0
for i = 1, 1000000 do
  local k = "k" .. tostring(i % 1000)
  if counts[k] ~= nil then
    counts[k] = counts[k] + 1
  else
    counts[k] = 1
    n = n + 1
  end
end
print(n, counts["k7"])
