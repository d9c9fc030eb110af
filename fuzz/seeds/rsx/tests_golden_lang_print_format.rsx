# print writes its arguments separated by single spaces and a newline, in
# the forms of docs/language.md: ints, floats always with a decimal point,
# bools, nil, raw strings at the top level, quoted inside lists and maps.
print(42, -7, 0)
print(2.5, 2.0, -0.5, 3.25, 1e3, 1.5e-7, 1e20, 0.1 + 0.2)
print(true, false, on, off, nil)
print("text", "")
print([1, "a", [true]], {"k": 1.5})
print([], {}, [[]], [nil, 2.0, "x"])
print({1: "int key", true: "bool key", "s": {"nested": [1]}})
func f() end
print(f, print, func (x) return x end)
print()
print("after an empty line")
print(1, "two", 3.0, [4])
