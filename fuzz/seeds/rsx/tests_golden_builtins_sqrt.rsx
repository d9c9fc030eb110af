# sqrt: always a float. Errors: negative numbers and non-numbers.
print(sqrt(16), sqrt(2), sqrt(0), sqrt(2.25))
try sqrt(-1) catch e; print(e) end
try sqrt("4") catch e; print(e) end
sqrt(-0.5)
