# The light sensor reads ambient light away from spots, bright over a white
# spot and dark over the black target (only within 10 cm).
import world
macro step
  move 1 by 1
end
macro turn
  move 2 by 1
end
print(sensor(1), world.here())
world.goto("w1")
print(sensor(1), world.here())
world.goto("target")
print(sensor(1), world.here())
