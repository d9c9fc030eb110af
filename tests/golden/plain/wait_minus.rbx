wait -
# Robix 1.1.0, observed: its Usbor got nothing, then error 101 token "-" line 0 column 5 characters 5..6.
