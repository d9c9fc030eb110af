outer
macro outer
macro inner; end
end
# Robix 1.1.0, observed: its Usbor got nothing, then error 512 token "macro" line 2 column 0 characters 18..23.
