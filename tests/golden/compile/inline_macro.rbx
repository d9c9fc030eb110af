move 1 to 100
move 1 to 200
move 1 to 300
