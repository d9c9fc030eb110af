# minpos may not go above maxpos.
minpos 1 1500
