move 1 to 100
pause 5
# Robix 1.1.0, observed: its Usbor got `move 1 to 100`, then error 517 token "" line 1 column 0 characters 14..21.
