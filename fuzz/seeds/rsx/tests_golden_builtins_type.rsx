# type: the name of a value's type.
func f() end
print(type(1), type(1.5), type("s"), type(true), type(nil))
print(type([]), type({}), type(f), type(print), type(func () end))
print(type(type(1)))
