# rsx: check
# `by` takes a number, not a position word (Rascal I6).
move 1 by maxpos
