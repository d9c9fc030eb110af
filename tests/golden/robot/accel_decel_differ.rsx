# A servo that speeds up and slows down at different rates: the velocity
# trapezoid (a triangle when the move is too short to reach top speed) uses
# `accel` for the first part and `decel` for the last, and follows a
# `maxspd` change. Expected times worked out by hand (units/s, units/s²;
# d/v + v/2a + v/2b for a trapezoid, p/a + p/b with p = sqrt(2d*ab/(a+b))
# for a triangle; durations round up to whole ms):
#   v = 100 * 20 = 2000, a = 5 * 1000 = 5000, b = 20 * 1000 = 20000;
#   the ramps cover v²/2a + v²/2b = 400 + 100 = 500 units.
#   1400 units: 0.7 + 0.2 + 0.05 = 0.95 s;  2800 units: 1.4 + 0.2 + 0.05
#   200 units, a triangle: p = 1264.9, 0.2530 + 0.0632 = 0.3162 s -> 317 ms
# accel 20, decel 5: 2600 units: 1.3 + 0.05 + 0.2; 200 units: 317 ms again
# maxspd 50 (1000 units/s): 2600 units: 2.6 + 0.025 + 0.1 = 2.725 s;
#   100 units, a triangle: p = 894.4, 0.0447 + 0.1789 = 0.2236 s -> 224 ms
maxspd 1 100
accel 1 5
decel 1 20
func timed(what, target)
  let t0 = time()
  move 1 to target
  print(what, time() - t0)
end
timed("1400 units", -1400)
timed("2800 units", 1400)
timed("200 units", 1200)
accel 1 20
decel 1 5
timed("2600 units, swapped", -1400)
timed("200 units, swapped", -1200)
maxspd 1 50
timed("2600 units, maxspd 50", 1400)
timed("100 units, maxspd 50", 1300)
