# Truthiness as in Python: false, nil, 0, 0.0, "", [] and {} are false;
# `and`/`or` return one of their operands and short-circuit.
for v in [false, nil, 0, 0.0, "", [], {}, true, 1, -1, 0.5, "0", [0], {a: nil}] do
  if v then print("true ", v) else print("false", v) end
end
print(1 and 2, 0 and 2, nil or "default", "x" or "y", false or nil)
let calls = 0
func side() calls = calls + 1; return true end
let r = false and side()
let s = true or side()
print(r, s, calls)
print(not nil, not "", not [1])
