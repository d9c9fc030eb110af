# A relative move past a limit is an error too, and so is a move past a
# limit that the program lowered.
maxpos 2 500
move 2 to 400
try move 2 by 200 catch e; print(e) end
move 2 by 100
print(pos(2))
minpos 3 -100
move 3 by -101
