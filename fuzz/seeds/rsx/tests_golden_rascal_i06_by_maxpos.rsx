# I6: a position word needs to, not by (Rascal 108).
move 1 by maxpos
