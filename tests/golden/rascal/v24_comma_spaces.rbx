accel 1,2 100
