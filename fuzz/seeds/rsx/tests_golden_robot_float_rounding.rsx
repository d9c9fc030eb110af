# Motion values are integers: floats round to the nearest, halves away from zero.
move 1 to 100.5
print(pos(1))
move 1 to -100.5
print(pos(1))
move 1 to 2.4
print(pos(1))
