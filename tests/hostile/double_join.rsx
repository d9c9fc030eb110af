let s = "ab"
while true do s = join([s, s], "") end
