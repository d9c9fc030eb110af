# Positions beyond minpos/maxpos are run-time errors, never a silent clamp.
move 2 to -1401
