local parts = {}
for i = 1, 40000 do parts[#parts + 1] = "abcdefghij" end
local s = table.concat(parts, "")
local n = 0
for i = 1, #s do
  if string.sub(s, i, i) == "e" then n = n + 1 end
end
print(#s, n)
