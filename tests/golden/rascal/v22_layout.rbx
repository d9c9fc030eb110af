move 1 to 0
