macro x
dance
end
move 1 to 100
# Robix 1.1.0, observed: its Usbor got `move 1 to 100`, no error.
