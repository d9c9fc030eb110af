# I5: a move group needs to or by (Rascal 107 "Move type required: to, by.").
move 1 300
