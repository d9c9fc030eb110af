# A servo number must be an int.
move "one" to 5
