let s = "no end
print(s)
let t = "\