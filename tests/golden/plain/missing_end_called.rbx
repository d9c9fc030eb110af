move 1 to 100
x 3
macro x
move 1 by 5
# Robix 1.1.0, observed: its Usbor got `move 1 to 100`; `move 1 by 5`, no error.
