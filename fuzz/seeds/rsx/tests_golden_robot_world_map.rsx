# The world module: distances, compass directions, travel times, clear legs.
import world
print(world.landmarks())
print(world.dist("origin", "target"), world.direction("origin", "target"), world.direction("target", "w2"))
print(world.travel_time("origin", "w1"))
print(world.clear("origin", "w2"), world.clear("origin", "target"))
print(world.landmark("w3"))
print(world.position(), world.here())
