# I18: groups need a comma between them (Rascal 103 "End of command expected.").
move 1 to 100 2 to 200
