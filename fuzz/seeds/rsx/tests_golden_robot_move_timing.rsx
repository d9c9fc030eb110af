# rsx: --trace
# Timing model: maxspd 100 = 2000 units/s, accel/decel 10 = 10000 units/s².
# 1000 units: 0.5 s cruise + 0.1 s + 0.1 s ramps = 700 ms.
move 1 to 1000
print(time())
# 100 units never reach top speed: a triangle of 100 + 100 ms.
move 1 by -100
print(time())
