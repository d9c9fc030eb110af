# rsx: --target emit
# V13: a digital output pulse of about 1 s (wait is in tenths).
digout 1 on; wait 10; digout 1 off           # ~1 s pulse
