total = 0
for round in range(200):
    xs = []
    for i in range(10000):
        xs.append(i * 2)
    for i in range(len(xs)):
        total = total + xs[i]
print(total)
