# rsx: check
# Undeclared names are resolve errors with a did-you-mean hint when a
# visible name is close: variables, functions and commands.
let speed = 10
func travel(d) return d / speed end
print(sped)
print(travl(3))
prnt("x")
speeed = 3
dance 2
