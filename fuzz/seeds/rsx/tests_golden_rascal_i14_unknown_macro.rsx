# I14: calling a macro that does not exist (Rascal 104).
dance 2
