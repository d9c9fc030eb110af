# rsx: --target emit
# V7: acceleration and deceleration on two lines.
accel 2 30
decel 2 15
