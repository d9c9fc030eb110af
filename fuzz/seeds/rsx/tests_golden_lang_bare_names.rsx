# A bare name as a statement runs a macro, or calls a zero-argument
# function (also one held in a variable); `name(args)` is a call whatever
# the spacing.
func react() print("react ran") end
react
let handler = react
handler
func add(a, b) return a + b end
print(add (1, 2), add(3, 4))
macro m; print("macro ran"); end
m
