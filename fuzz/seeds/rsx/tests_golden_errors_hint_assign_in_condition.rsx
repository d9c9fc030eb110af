# rsx: check
# `=` where a comparison was meant: the hint says `==`.
let x = 1
if x = 1 then print("one") end
while x = 2 do x = x + 1 end
print(x = 1)
