# rsx: check
# A block may not define a name twice as functions, as a function and a
# variable, or as a function and a parameter (its functions are hoisted).
func outer(g)
  func f() return 1 end
  func f() return 2 end
  func g() return 3 end
  let f = 4
  return f()
end
