# abs: ints stay ints, floats stay floats. Errors: non-numbers, and the
# one int with no positive counterpart.
print(abs(-3), abs(3), abs(0), abs(-2.5), abs(2.5))
try abs("-3") catch e; print(e) end
try abs(-9223372036854775807 - 1) catch e; print(e) end
abs(nil)
