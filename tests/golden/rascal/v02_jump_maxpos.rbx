jump 1 to maxpos
