# invert takes on or off (Rascal "State expected: on, off.").
invert 1 5
