accdec 1,3 25
