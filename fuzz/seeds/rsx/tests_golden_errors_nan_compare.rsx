# nan has no order: comparing it is an error that says so (not "cannot
# compare float with float"), in `<` as in min, max and sort.
let n = float("nan")
try print(n < 1) catch e print(e) end
try print(max(n, 1)) catch e print(e) end
try print(min([2, n])) catch e print(e) end
try print(sort([1, n, 2])) catch e print(e) end
print(n == n, n != n)
print(n >= n)
