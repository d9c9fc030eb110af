# A value in parentheses right after a servo number is the command's
# value, not a call of the servo number (which would leave no value); a
# call that leaves a value is still a call.
let s = 5
let n = 2
func f(x) return x end
maxspd 1 (s + 10)
maxspd n (s * 4)
maxspd f(3) 30
maxspd 4, f(5) (s + 20)
invert 6 (1 > 2)
power 1, 2 (s * 10)
move 2 to (s * 2)
print(prop(1, "maxspd"), prop(2, "maxspd"), prop(3, "maxspd"), prop(4, "maxspd"), prop(5, "maxspd"))
print(prop(6, "invert"), prop(1, "power"), pos(2))
