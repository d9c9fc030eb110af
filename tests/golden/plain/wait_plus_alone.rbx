wait +
move 1 to 3
# Robix 1.1.0, observed: its Usbor got `move 1 to 3`, waitCount 0, no error.
