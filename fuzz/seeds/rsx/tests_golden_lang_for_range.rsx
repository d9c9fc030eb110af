# for i = a to b: inclusive; `step` sets the increment; a range that is
# empty from the start runs no iteration; float bounds count in floats.
for i = 1 to 3 do print(i) end
for i = 0 to 10 step 4 do print(i) end
for i = 5 to 4 do print("never") end
for x = 0.5 to 2 step 0.5 do print(x) end
let n = 0
for i = 1 to 100 do n = n + i end
print(n)
