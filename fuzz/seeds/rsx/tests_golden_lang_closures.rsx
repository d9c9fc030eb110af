# Closures capture variables, not values: a counter keeps its state, two
# counters are independent, two closures can share one variable, and each
# loop iteration has its own loop variable.
func counter()
  let c = 0
  return func () c = c + 1; return c end
end
let a = counter()
let b = counter()
a(); a()
print(a(), b())
func pair()
  let v = 0
  return [func () v = v + 10 end, func () return v end]
end
let p = pair()
p[0](); p[0]()
print(p[1]())
let fs = []
for i = 1 to 3 do push(fs, func () return i * i end) end
print(fs[0](), fs[1](), fs[2]())
let base = 100
let add_base = func (x) return x + base end
base = 200
print(add_base(1))
