names = ["k" + str(i) for i in range(1000)]
counts = {}
for round in range(2000):
    for name in names:
        if name in counts:
            counts[name] = counts[name] + 1
        else:
            counts[name] = 1
print(len(counts), counts["k7"])
