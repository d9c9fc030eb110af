# Int overflow is a run-time error, never a wrap: + - * // unary - abs.
const MAX = 9223372036854775807
const MIN = -9223372036854775807 - 1
for op in ["+", "-", "*", "//", "neg", "abs"] do
  try
    if op == "+" then print(MAX + 1)
    elseif op == "-" then print(MIN - 1)
    elseif op == "*" then print(MAX * 2)
    elseif op == "//" then print(MIN // -1)
    elseif op == "neg" then print(-MIN)
    else print(abs(MIN)) end
  catch e
    print(op, "->", e)
  end
end
print(MAX + 1.0)
let big = MAX
big = big * 3
