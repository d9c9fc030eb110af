# A servo without power cannot move.
power 3 off
move 3 to 100
