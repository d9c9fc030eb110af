# Setting each property, then reading it back; `default` restores it.
maxspd 1 50; accel 1 20; decel 1 30
minpos 1 -1000; maxpos 1 1000; initpos 1 100; p0pos 1 3100
invert 1 on; power 1 60
for name in ["maxspd", "accel", "decel", "minpos", "maxpos", "initpos", "p0pos", "invert", "power"] do
  print(name, prop(1, name))
end
maxspd 1 default; accel 1 default; decel 1 default
minpos 1 default; maxpos 1 default; initpos 1 default; p0pos 1 default
invert 1 off; power 1 on
print(prop(1, "maxspd"), prop(1, "accel"), prop(1, "decel"), prop(1, "minpos"), prop(1, "maxpos"), prop(1, "initpos"), prop(1, "p0pos"), prop(1, "invert"), prop(1, "power"))
