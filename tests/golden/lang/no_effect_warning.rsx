# A statement that computes a value and drops it is a warning (probably a
# mistake: `x == 2` for `x = 2`); the program runs.
let x = 1
x == 2
x + 1
[x, x * 2]
print(x)
