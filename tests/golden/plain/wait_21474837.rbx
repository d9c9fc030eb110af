move 1 to 10
wait 21474837
move 1 to 20
# Robix 1.1.0, observed: its Usbor got `move 1 to 10`, then error 101 token "21474837" line 1 column 5 characters 18..26.
