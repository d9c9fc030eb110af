x
macro x
move 1 by 5
macro y
move 2 to 5
end
# Robix 1.1.0, observed: its Usbor got `move 1 by 5`, then error 512 token "macro" line 3 column 0 characters 22..27.
