macro m
move 1 to 100
end
macro m
move 1 to 200
end
m
# Robix 1.1.0, observed: its Usbor got `move 1 to 100`, no error.
