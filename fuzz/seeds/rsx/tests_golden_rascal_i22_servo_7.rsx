# I22: the Classic pod has servos 1..6; servo 7 is a run-time error.
move 7 to 0
