move 1 to 1;move 1 to 2;move 1 to 3; wait z
# Robix 1.1.0, observed: its Usbor got `move 1 to 1`; `move 1 to 2`; `move 1 to 3`, then error 101 token "z" line 0 column 29 characters 54..55.
