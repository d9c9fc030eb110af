# Rates must be 1..10000 (Rascal I17).
maxspd 1 0
