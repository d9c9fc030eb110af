move 1 to 100
dance 2
move 1 to 200
# Robix 1.1.0, observed: its Usbor got `move 1 to 100`, then error 104 token "dance" line 1 column 0 characters 14..19.
