wait +2
move 1 to 100
# Robix 1.1.0, observed: its Usbor got `move 1 to 100`, waitCount 2, no error.
