let m = {}
let i = 0
while true do m[i] = [i]; i = i + 1 end
