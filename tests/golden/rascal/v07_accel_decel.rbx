accel 2 30
decel 2 15
