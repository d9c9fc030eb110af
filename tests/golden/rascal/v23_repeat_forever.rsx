# rsx: --max-steps 5
# V23: `sway 0` repeats until the script is stopped: here the step limit
# stops it after five repetitions of its two moves (the trace shows them
# alternate, on and on), an error of the limit, at the call (exit 1).
# (lang/repeat_negative.rsx runs a count of 0 that stops itself.)
macro sway; move 4 by 200; move 4 by -200; end
sway 0                                       # runs until stopped
