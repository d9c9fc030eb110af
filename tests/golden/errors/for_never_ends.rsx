# A numeric `for` that could never end is an error before its first round:
# a nan start or end (as a nan step already is), a step too small to change
# the variable, and more rounds than the float counter can count.
try for i = 1 to float("nan") do print(i) end catch e print(e) end
try for i = float("nan") to 3 do print(i) end catch e print(e) end
try for i = 1.0e300 to 1.0e300 + 1 do print(i) end catch e print(e) end
try for i = 0.0 to 1.0e17 do print(i) end catch e print(e) end
try for i = 1 to float("inf") do print(i); break end catch e print(e) end
# These end: an empty range, a large but countable range.
for i = 3 to float("-inf") do print(i) end
let n = 0
for i = 1.0e15 to 1.0e15 + 4 step 0.5 do n = n + 1 end
print(n)
for i = 1 to float("nan") step -1 do print(i) end
