# Macros: no parameters, a body of any statements, run by a bare name;
# `name N` repeats N times, and so does `name (expr)` (`name(expr)`, no
# blank, is an error: errors/macro_arguments.rsx).
let count = 0
macro tick
  count = count + 1
  print("tick", count)
end
macro twice_tick
  tick 2
end
tick
tick 2
let n = 1
tick (n + 1)
tick()
twice_tick
let k = 3
tick k
print(count)
