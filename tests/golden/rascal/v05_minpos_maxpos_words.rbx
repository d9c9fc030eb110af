move 5 to minpos, 6 to maxpos
