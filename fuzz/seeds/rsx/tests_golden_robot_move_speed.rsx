# rsx: --trace
# Halving maxspd slows the cruise: 1000 units at 1000 units/s = 1.0 s + 2 x 50 ms ramps.
maxspd 1 50
move 1 to 1000
print(time())
