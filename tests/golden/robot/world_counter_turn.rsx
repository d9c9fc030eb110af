# rsx: --world world_counter_turn.toml
# A gait that turns both ways: `goto` takes the shorter turn (to face west
# from north, 6 counter turns of 15 degrees, not 18 clockwise ones; then
# east, 12 turns either way: clockwise), and a counter turn turns the pose
# back. The trace counts the turns.
import world
macro step; move 1 to 100; move 1 to 0; end
macro turn; move 2 to 100; move 2 to 0; end
macro back; move 3 to 100; move 3 to 0; end
print(world.position().heading)
back
print(world.position().heading)
turn
print(world.position().heading)
print(world.goto("west"), world.position().heading)
print(world.goto("east"), world.position().heading)
