move 1 to 10
wait 42949673
move 1 to 20
# Robix 1.1.0, observed: its Usbor got `move 1 to 10`; `move 1 to 20`, waitCount 0, no error.
