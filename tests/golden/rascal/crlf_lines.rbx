move 1 to 0
move 2 to 300
move 2 to 300
