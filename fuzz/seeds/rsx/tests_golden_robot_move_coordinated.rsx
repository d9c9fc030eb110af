# rsx: --trace
# A coordinated move lasts as long as its slowest servo: servo 2 (1400
# units) sets the duration, servo 1 (200 units) is slowed to arrive with it.
move 1 to 200, 2 to 1400
print(time(), pos(1), pos(2))
