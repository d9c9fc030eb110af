# float: ints, bools (like int: true is 1.0) and numeric strings become
# floats. Errors: other strings and other types.
print(float(2), float(-1), float(2.5), float("2.5"), float("1e3"), float(" 7 "))
print(float(true), float(false), int(true), float(on) + 0.5)
for v in ["x", "", nil, [1]] do
  try float(v) catch e; print(e) end
end
float("one")
