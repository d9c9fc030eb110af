# Top-level func and macro definitions are hoisted: they can be used above
# the line that defines them.
print(square(7))
greet 2
print(twice_square(3))
func square(x) return x * x end
func twice_square(x) return 2 * square(x) end
macro greet
  print("hello")
end
