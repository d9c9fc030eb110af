# str: the print form of any value (strings unchanged).
print(str(42) + "|" + str(-2.0) + "|" + str(true) + "|" + str(nil) + "|" + str("s"))
print(str([1, "a"]), str({k: 1}), len(str(1e20)))
print(type(str(7)))
