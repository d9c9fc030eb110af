move 1 to -300, 2 to 450, 3 by 100
