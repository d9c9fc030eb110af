macro nod
move 2 by 100
end
nod	3
# Robix 1.1.0, observed: its Usbor got nothing, then error 104 token "nod\t3" line 3 column 0 characters 28..33.
