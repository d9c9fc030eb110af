move 1 to 1
move 1 to 2
