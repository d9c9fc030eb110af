local parts = {}
for i = 1, 300000 do
  parts[#parts + 1] = "item" .. tostring(i)
end
local s = table.concat(parts, ",")
local back = {}
for p in string.gmatch(s, "[^,]+") do back[#back + 1] = p end
local total = 0
for _, p in ipairs(back) do
  total = total + #p
end
print(#s, #back, total)
