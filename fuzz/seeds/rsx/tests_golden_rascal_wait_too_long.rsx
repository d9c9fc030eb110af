# The Robix Nexus computes a wait's milliseconds in a 32-bit int: 21474836
# tenths is the longest it accepts, and rsx refuses longer ones too.
# rsx: --target emit
wait 21474836              # about 24.8 days: the longest
let t = 3000000
wait t * 10
