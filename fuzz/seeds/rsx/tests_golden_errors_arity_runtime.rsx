# A function value called with the wrong number of arguments fails when
# the call runs.
func pair(a, b) return [a, b] end
let f = pair
try f(1) catch e; print(e) end
let g = len
try g(1, 2) catch e; print(e) end
let h = time
h(1)
