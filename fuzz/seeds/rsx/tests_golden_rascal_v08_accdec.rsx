# rsx: --target emit
# V8: accel and decel together, on a list.
accdec 1,3 25
