local names = {}
for i = 0, 999 do names[#names + 1] = "k" .. tostring(i) end
local counts = {}
local n = 0
for round = 1, 2000 do
  for _, name in ipairs(names) do
    if counts[name] ~= nil then
      counts[name] = counts[name] + 1
    else
      counts[name] = 1
      n = n + 1
    end
  end
end
print(n, counts["k7"])
