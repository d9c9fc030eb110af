# rsx: --target emit
# V1: move every servo to its initpos; the value word is kept.
move all to initpos
