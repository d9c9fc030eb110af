# String building: 300 000 numbered items joined, split again, and
# measured.
let parts = []
for i = 1 to 300000 do
  push(parts, "item" + str(i))
end
let s = join(parts, ",")
let back = split(s, ",")
let total = 0
for p in back do
  total = total + len(p)
end
print(len(s), len(back), total)
