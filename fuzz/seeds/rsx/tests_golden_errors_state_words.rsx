# rsx: check
# A word that is not on/off after digout, invert or power is not a state
# (not a variable to declare, as it would be elsewhere).
digout 1 yes
invert 2 yes
power 3 full
let level = 50
power 4 level
