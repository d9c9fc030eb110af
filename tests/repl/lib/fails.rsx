let half = 21
print("before the error")
let x = [1, 2][5]
