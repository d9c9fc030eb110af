# assert(cond, msg): nothing when cond is true (truthiness), else a
# run-time error with the message (catchable).
assert(true)
assert(1, "one is true")
assert([0])
try assert(0) catch e; print(e) end
try assert("", "empty string") catch e; print(e) end
let speed = -5
assert(speed >= 0, "speed must not be negative")
