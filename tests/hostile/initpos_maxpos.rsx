initpos 1 1000
maxpos 1 500
restart
print(pos(1))
