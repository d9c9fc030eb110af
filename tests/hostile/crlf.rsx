print("line 1")
print("line 2")
print(oops)
