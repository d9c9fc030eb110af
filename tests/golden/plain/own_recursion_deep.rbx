macro a; b; end
macro b; c; end
macro c; a; end
move 1 to 1
a
# Robix 1.1.0, observed: its Usbor got `move 1 to 1`, then error 513 token "a" line 2 column 8 characters 41..42.
