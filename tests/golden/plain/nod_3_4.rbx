macro nod
move 2 by 100
end
nod 3 4
# Robix 1.1.0, observed: its Usbor got `move 2 by 100`, no error.
