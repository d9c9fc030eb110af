# rsx: compile
# A plain macro repeated forever (count 0 or less) is recorded from one run.
macro sway; move 4 by 200; move 4 by -200; end
move 4 to 0
sway 0
