# rsx: --world world_file.toml
# --world gives the program another arena (its landmarks, gait, sensor):
# the robot starts facing east, walks 4 steps of 10 cm to the white spot.
import world
macro step; move 1 to 100; move 1 to 0; end
macro turn; move 2 to 100; move 2 to 0; end
print(world.landmarks(), world.here(), world.position().heading)
print(world.goto("spot"), world.here(), sensor(2), sensor(1))
