# power is a percentage 0..100 (Rascal I16).
power 1 150
