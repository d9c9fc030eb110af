# Every servo property of the Classic pod at startup (docs/robot.md defaults).
for name in ["pos", "minpos", "maxpos", "initpos", "p0pos", "maxspd", "accel", "decel", "invert", "pinned", "power", "absi"] do
  print(name, prop(1, name))
end
