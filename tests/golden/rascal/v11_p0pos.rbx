p0pos 5 3100
