counts = {}
for i in range(1, 1000001):
    k = "k" + str(i % 1000)
    if k in counts:
        counts[k] = counts[k] + 1
    else:
        counts[k] = 1
print(len(counts), counts["k7"])
