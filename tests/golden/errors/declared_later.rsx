# rsx: check
# A variable used above its `let`: the error says where it is declared.
print(speed)
let speed = 10
