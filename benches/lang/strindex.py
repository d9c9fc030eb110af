s = "".join(["abcdefghij"] * 40000)
n = 0
for i in range(len(s)):
    if s[i] == "e":
        n = n + 1
print(len(s), n)
