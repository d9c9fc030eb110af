# print: any number of arguments, separated by single spaces, then a
# newline; it returns nil. Errors: none (every value prints).
print()
print("one")
print("a", 1, 2.5, true, nil, [1], {"k": "v"})
let r = print("returns")
print(r)
