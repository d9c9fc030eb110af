# rsx: --target emit
# Plain Rascal is a subset: every command becomes its canonical line.
MOVE All To InitPos
move 1,2,3 to 0; move 4 by -250
move 1 to -300, 2 to 450, 3 by 100
move 5 to minpos, 6 to maxpos
maxspd all 50
accel 2 30
decel 2 15
accdec 1,3 25
minpos 4 -1000; maxpos 4 1000
initpos all default
p0pos 5 3100
invert 6 on
digout 1 on; wait 10; digout 1 off
power all 60; power 2 off; power 2 on
accel 1, 2 100
move 1 to 0: move 2 to 0
