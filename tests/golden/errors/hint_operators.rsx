# rsx: check
# Operators of other languages: each is named with the rsx one, and read
# as it, so the rest of the line gives no second error.
let a = 1
let b = [0]
if a && a then print(1) end
if a || !a then print(2) end
if a <> 2 then print(3) end
if a =! 2 then print(4) end
a += 1
b[0] -= 2
a++
a--
let 𝛼 = 1
