def make_adder(k):
    return lambda x: x + k
def twice(f, x):
    return f(f(x))
adders = []
for i in range(10):
    adders.append(make_adder(i))
total = 0
for i in range(1, 400001):
    f = adders[i % 10]
    total = total + f(i)
for i in range(1, 300001):
    total = total + twice(adders[i % 10], i)
print(total)
