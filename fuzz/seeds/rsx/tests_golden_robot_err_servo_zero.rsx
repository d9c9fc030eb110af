# Servos are numbered from 1.
maxspd 0 50
