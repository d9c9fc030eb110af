move 1 to 100
