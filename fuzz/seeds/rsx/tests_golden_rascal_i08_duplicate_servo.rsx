# I8: a servo may appear once per command (Rascal 106).
move 1,1 to 0
