# pos(servo) is the current position; prop(servo, name) reads any servo
# property (name case-insensitive), with the Classic pod's defaults.
# Errors: servos outside the pod, unknown property names, wrong types.
for name in ["pos", "minpos", "maxpos", "initpos", "p0pos", "maxspd", "accel", "decel", "invert", "pinned", "power", "absi"] do
  print(name, prop(1, name))
end
move 1 to 1400, 2 to -250
maxspd 2 50
invert 3 on
power 4 40
print(pos(1), pos(2), prop(1, "pinned"), prop(2, "MaxSpd"), prop(3, "invert"), prop(4, "power"))
try pos(7) catch e; print(e) end
try pos(0) catch e; print(e) end
try pos("1") catch e; print(e) end
try prop(1, "colour") catch e; print(e) end
try prop(1, 5) catch e; print(e) end
prop(9, "pos")
