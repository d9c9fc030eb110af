# func definitions are hoisted in every block, as at the top level: a
# block's functions can be called above their definition and call each
# other, and they see every variable of their block (nil before its let has
# run). Closures over the block's variables keep working, one per loop turn.
func outer(n)
  func even(n)
    if n == 0 then return true end
    return odd(n - 1)
  end
  func odd(n)
    if n == 0 then return false end
    return even(n - 1)
  end
  return [even(n), odd(n)]
end
print(outer(10), outer(7))
func early()
  let r = twice(5)
  func twice(x) return 2 * x end
  return r
end
print(early())
func counter()
  let count = 0
  func inc()
    count = count + 1
    return count
  end
  inc(); inc()
  return inc
end
let c = counter()
print(c())
func later()
  func show() return total end
  let before = show()
  let total = 5
  return [before, show()]
end
print(later())
for i = 1 to 3 do
  func get() return i * k end
  let k = 10
  print(get())
end
let fs = []
for i = 1 to 3 do
  let j = i
  func f() return j end
  push(fs, f)
end
print(fs[0](), fs[1](), fs[2]())
if true then
  print(sq(4))
  func sq(x) return x * x end
end
