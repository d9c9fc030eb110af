wait 1e3
# Robix 1.1.0, observed: its Usbor got nothing, then error 101 token "1e3" line 0 column 5 characters 5..8.
