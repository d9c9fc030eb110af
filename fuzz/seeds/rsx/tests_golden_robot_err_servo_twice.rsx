# A servo may appear only once in one command (Rascal error 106).
move 1 to 100, 1 by 50
