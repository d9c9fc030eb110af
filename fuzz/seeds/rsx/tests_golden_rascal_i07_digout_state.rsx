# I7: digout needs on or off (Rascal 110): `yes` is not a state, found
# before running; a number other than 0/1 fails when the command runs (i07b).
digout 1 yes
