accel 1, 2 100
# Robix 1.1.0, observed: its Usbor got `accel 1, 2 100`, no error.
