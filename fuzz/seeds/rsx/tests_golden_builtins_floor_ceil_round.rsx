# floor, ceil and round return ints; round halves away from zero; ints
# pass through. Errors: non-numbers and floats too large for an int.
print(floor(2.7), floor(-2.5), floor(3), ceil(2.1), ceil(-2.1), ceil(4))
print(round(2.5), round(-2.5), round(2.4), round(-2.6), round(0.5), round(7))
print(type(floor(1.5)), type(ceil(1.5)), type(round(1.5)))
try floor("1") catch e; print(e) end
try ceil(nil) catch e; print(e) end
try round([]) catch e; print(e) end
try round(1e300) catch e; print(e) end
floor(true)
