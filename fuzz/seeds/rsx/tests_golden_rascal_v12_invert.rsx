# rsx: --target emit
# V12: reverse a servo's direction.
invert 6 on
