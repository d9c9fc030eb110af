# Run-time messages quote a function's name as its definition spells it.
func ReachOut(p)
  return [1, 2][p]
end
let f = reachout
print(f)
try f(1, 2) catch e; print(e) end
REACHOUT(5)
