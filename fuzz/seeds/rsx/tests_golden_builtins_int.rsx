# int: truncates floats toward zero, parses strings of digits (spaces
# around are allowed), bools are 0/1. Errors: other strings, other types,
# floats too large for an int.
print(int(3.9), int(-3.9), int(2.0), int(7), int(true), int(false))
print(int("42"), int(" -7 "), int("+5"))
for v in ["abc", "1.5", "", [], nil, 1e19] do
  try int(v) catch e; print(e) end
end
int("12abc")
