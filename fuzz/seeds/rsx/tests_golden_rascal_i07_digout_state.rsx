# I7: digout needs on or off (Rascal 110): `yes` is an undeclared name in rsx,
# and a number other than 0/1 fails when the command runs (see i07b).
digout 1 yes
