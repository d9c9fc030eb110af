# rsx: compile
# synchronize(ms) waits on the robot clock, so compiling it is refused
# (a plain pause is `wait`).
move 1 to 500
wait 15
move 1 to 0
synchronize(1500)
