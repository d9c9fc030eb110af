# A hoisted function may run before a variable it reads has been declared:
# the variable is nil until its `let` has run, at the top level as in a
# block; once the `let` has run, the same call sees it.
print(total())
func total() return base end
let base = 41
print(total())
func block()
  print(inner())
  func inner() return local end
  let local = 1
  print(inner())
end
block()
