# range(n) is [0, n); range(a, b) is [a, b); an optional third argument is
# the step (may be negative). Errors: non-ints, a step of 0, huge ranges.
print(range(4), range(0), range(-2))
print(range(2, 5), range(5, 2))
print(range(0, 10, 3), range(5, 0, -2), range(0, 5, -1))
for i in range(3) do print(i) end
try range(1.5) catch e; print(e) end
try range(1, 5, 0) catch e; print(e) end
try range(100000000) catch e; print(e) end
range("3")
