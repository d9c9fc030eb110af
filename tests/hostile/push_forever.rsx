let l = []
while true do push(l, "x" + str(len(l))) end
