# rsx: compile
# synchronize(ms) in whole tenths becomes `wait`; anything else is refused.
move 1 to 500
synchronize(1500)
move 1 to 0
synchronize(250)
