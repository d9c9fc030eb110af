# I17: maxspd is 1..10000 (Rascal 102).
maxspd 1 0
