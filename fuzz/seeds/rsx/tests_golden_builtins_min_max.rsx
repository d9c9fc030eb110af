# min/max: of their arguments, or of the items of one list argument;
# numbers compare by value across int and float, strings alphabetically.
# Errors: an empty list, values that cannot be compared, other types.
print(min(3, 1, 2), max(3, 1, 2), min([4, 5, -1]), max([2.5]), min(7))
print(min(1, 0.5), max(2, 2.5), min("pear", "apple"), max(["b", "a"]))
try min([]) catch e; print(e) end
try max(1, "a") catch e; print(e) end
try min(nil, 1) catch e; print(e) end
try max([1], [2]) catch e; print(e) end
max([])
