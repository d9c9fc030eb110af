let s = "ab"
while true do s = s + s end
