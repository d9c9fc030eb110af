# rsx: check
# Calls of builtins with the wrong number of arguments are found before the
# program runs (every one is reported).
print(len())
print(len(1, 2))
print(time(1))
print(min())
print(range(1, 2, 3, 4))
print(pos())
print(str(), type())
push([1])
print(has({}), prop(1), sensor(), random(1))
synchronize()
assert()
