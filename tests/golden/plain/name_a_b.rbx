macro a-b
move 1 by 10
end
a-b
# Robix 1.1.0, observed: its Usbor got `move 1 by 10`, no error.
