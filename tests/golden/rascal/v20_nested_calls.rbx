move 1 to -700
move 1 to 700
move 1 to -700
move 1 to 700
move 1 to -700
move 1 to 700
