macro a: move 1 by 3: end: a 2
# Robix 1.1.0, observed: its Usbor got `move 1 by 3`; `move 1 by 3`, no error.
