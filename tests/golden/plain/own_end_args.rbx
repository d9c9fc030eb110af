macro a; move 1 by 1; end
end 2
# Robix 1.1.0, observed: its Usbor got nothing, then error 104 token "end" line 1 column 0 characters 26..29.
