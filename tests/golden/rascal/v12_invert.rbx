invert 6 on
