# Closures and calls: adders made by a function, called through a list and
# through a higher-order function, 1 M calls.
func make_adder(k)
  return func(x) return x + k end
end
func twice(f, x)
  return f(f(x))
end
let adders = []
for i = 0 to 9 do push(adders, make_adder(i)) end
let total = 0
for i = 1 to 400000 do
  let f = adders[i % 10]
  total = total + f(i)
end
for i = 1 to 300000 do
  total = total + twice(adders[i % 10], i)
end
print(total)
