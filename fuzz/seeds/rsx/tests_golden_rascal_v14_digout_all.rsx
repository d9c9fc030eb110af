# rsx: --target emit
# V14: every digital output off.
digout all off
