# accel above 10000 is out of range.
accel 2 10001
