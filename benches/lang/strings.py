parts = []
for i in range(1, 300001):
    parts.append("item" + str(i))
s = ",".join(parts)
back = s.split(",")
total = 0
for p in back:
    total = total + len(p)
print(len(s), len(back), total)
