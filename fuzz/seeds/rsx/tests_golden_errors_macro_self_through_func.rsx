# A macro that reaches itself through a function is caught when the call
# runs (the static check sees only macro-to-macro calls).
macro a
  print("in a")
  f()
end
func f() a end
a
