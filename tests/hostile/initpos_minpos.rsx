initpos 1 -1000
minpos 1 -500
restart
print(pos(1))
