macro outer
macro inner; end
end
outer
# Robix 1.1.0, observed: its Usbor got nothing, then error 511 token "" line 2 column 0 characters 29..32.
