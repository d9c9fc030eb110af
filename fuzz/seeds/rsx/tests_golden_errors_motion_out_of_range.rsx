# rsx: --target emit
# A target beyond minpos/maxpos is a run-time error pointing at the value,
# never a silent clamp; the commands before it were emitted.
let home = 100
move 1 to home
move 1 to home + 2000
print("not reached")
