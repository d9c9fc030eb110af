move 1 to -200
move 1 to 0
move 1 to 200
move 2 to -200
move 2 to 0
move 2 to 200
maxspd all 50
