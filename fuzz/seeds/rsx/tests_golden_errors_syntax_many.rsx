# Several independent syntax errors: the parser recovers at the end of each
# line and reports every one with its line.
let a =
print(1 +)
move 1 too 5
let b = (1, 2)
print("this line is fine")
let = 3
move 1 to 100 2 to 200
