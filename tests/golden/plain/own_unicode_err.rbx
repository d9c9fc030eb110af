move 1 to 10; 😀 x; wait y
# Robix 1.1.0, observed: its Usbor got `move 1 to 10`, then error 104 token "😀" line 0 column 13 characters 14..16.
