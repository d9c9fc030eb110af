move 3 to 600
move 3 to -600
move 3 to 600
move 3 to -600
