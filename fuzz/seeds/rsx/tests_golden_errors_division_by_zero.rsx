# Division and modulo by zero are run-time errors for ints and floats.
for pair in [[1, 0], [1.5, 0.0], [7, 0.0]] do
  try print(pair[0] / pair[1]) catch e; print("/", e) end
  try print(pair[0] // pair[1]) catch e; print("//", e) end
  try print(pair[0] % pair[1]) catch e; print("%", e) end
end
let n = 0
print(10 / n)
