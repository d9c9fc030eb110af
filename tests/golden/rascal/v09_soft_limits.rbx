minpos 4 -1000
maxpos 4 1000
