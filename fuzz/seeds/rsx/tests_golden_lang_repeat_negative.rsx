# `name -N` at the start of a statement (a space before `-`, none after) is
# Rascal's repeat with a count of N <= 0: run until stopped. Here the macro
# stops itself with an error after 3 runs. With a variable, `x -1` is a
# subtraction, and `y = x -2` is one anywhere.
let runs = 0
macro sway
  runs = runs + 1
  if runs == 3 then error("stopped after 3") end
end
try
  sway -1
catch e
  print(e, runs)
end
runs = 0
try
  sway 0
catch e
  print(e, runs)
end
let x = 10
x -1
let y = x -2
print(x, y, x - 1, x-1)
# After `catch` (no name), a statement may follow directly: the rule holds.
runs = 1
try
  try error("x") catch sway -1 end
catch e
  print(e, runs)
end
