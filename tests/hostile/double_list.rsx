let l = [1, 2]
while true do l = l + l end
