move 2 to 300
move 2 to -300
move 2 to 300
move 2 to -300
