# rsx: check
# A position word (minpos, maxpos, initpos) needs `to`; `by` takes a number.
move 1 by maxpos
jump 2 to 100, 3 by initpos
