# I7 with a value: digout 1 2 is not a state (Rascal 110 "State expected: on, off.").
digout 1 2
