macro nod
move 2 by 100
end
nod 1
nod -
# Robix 1.1.0, observed: its Usbor got `move 2 by 100`; `move 2 by 100`, no error.
