# Functions are values: passed as arguments, stored in lists and maps,
# returned, and anonymous `func (x) ... end` expressions; builtins too.
func twice(f, x) return f(f(x)) end
func inc(x) return x + 1 end
print(twice(inc, 5))
print(twice(func (s) return s + "!" end, "hi"))
let table = {double: func (x) return x * 2 end, name: str}
print(table.double(21), table.name(7) + "?")
let pipeline = [inc, abs, func (x) return -x end]
let v = -3
for f in pipeline do v = f(v) end
print(v)
print((func (a, b) return a * b end)(6, 7))
func compose(f, g) return func (x) return f(g(x)) end end
print(compose(len, str)(12345))
print(type(inc), type(len))
