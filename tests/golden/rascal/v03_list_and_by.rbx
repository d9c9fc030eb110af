move 1,2,3 to 0
move 4 by -250
