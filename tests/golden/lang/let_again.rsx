# A second `let` of a name makes a new variable, at the top level as in a
# function or a block: a function made before it keeps the first; code
# after it (and the hoisted functions, which see their block's last
# declaration) sees the new one. Assigning changes the one variable.
let x = 1
let f = func () return x end
let x = "two"
print(f(), x)
func g()
  let y = 1
  let h = func () return y end
  let y = "two"
  print(h(), y)
end
g()
func k()
  let z = 1
  let h = func () return z end
  func last() return z end
  let z = "two"
  print(h(), last(), z)
end
k()
let w = 1
let seen = func () return w end
w = 2
print(seen())
