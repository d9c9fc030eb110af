# rsx: check
# V23: `sway 0` repeats until the script is stopped, so it is checked, not
# run (lang/repeat_negative.rsx runs a count of 0 that stops itself).
macro sway; move 4 by 200; move 4 by -200; end
sway 0                                       # runs until stopped
