# rsx: check
# A call of a top-level `func` by its name with the wrong number of
# arguments is found before the program runs, like a builtin's (every one
# is reported, wherever it is: in a function, a statement call, a branch
# that never runs).
print("never printed")
func pair(a, b) return [a, b] end
func hello() print("hi") end
print(pair(1))
func later()
  return pair(1, 2, 3)
end
if false then hello(1) end
pair
