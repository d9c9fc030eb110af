# A nested func is defined where it stands (not hoisted) and is local to
# its block; it may call itself and see the enclosing function's variables.
func outer(n)
  let factor = 3
  func scale(x) return x * factor end
  func countdown(k)
    if k == 0 then return [] end
    return [k] + countdown(k - 1)
  end
  return [scale(n), countdown(n)]
end
print(outer(3))
