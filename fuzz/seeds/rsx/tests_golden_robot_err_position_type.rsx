# A position must be a number.
move 1 to "far"
