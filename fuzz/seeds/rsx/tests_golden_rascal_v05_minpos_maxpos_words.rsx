# rsx: --target emit
# V5: the minpos and maxpos words as targets.
move 5 to minpos, 6 to maxpos
