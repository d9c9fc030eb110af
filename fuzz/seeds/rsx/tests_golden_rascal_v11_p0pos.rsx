# rsx: --target emit
# V11: move servo 5's physical zero.
p0pos 5 3100
