move 1 to 100; wait x
# Robix 1.1.0, observed: its Usbor got `move 1 to 100`, then error 101 token "x" line 0 column 33 characters 34..35.
