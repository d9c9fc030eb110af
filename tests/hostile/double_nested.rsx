let l = ["abc"]
while true do l = [l, l] end
