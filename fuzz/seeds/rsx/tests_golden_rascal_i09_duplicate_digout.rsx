# I9: a digout may appear once per command (Rascal 105).
digout 2,2 on
