# Number literals: ints, negative ints, decimals and exponents (floats).
print(42, -7, 3.25, 1e3, 1E3, 2.5e-3, 12e+1, 0.0)
print(type(42), type(1e3), type(3.25))
print(9223372036854775807)
