# rsx: --target emit
# V16: wait 0 lets motion finish before the next command.
move 1 to 500; wait 0; digout 2 on           # wait 0 = let motion finish
