# walker.rsx — A3, the mobile robot of the seed paper: a three-legged
# shuffling walker in the 2 m x 2 m arena (examples/arena.toml, also built
# in). It walks from the origin to the black target and back, and reports
# each landmark it passes with its robot time.
#
#   rsx run examples/walker.rsx --virtual-time --trace
#
# The arena names the gait: `step` takes one 5 cm step forward, `turn`
# turns 15 degrees clockwise and `turn_left` 15 degrees the other way.
# Running them moves the simulated robot; `world.goto` turns the shorter
# way round.
import world

# Legs: servos 1-3 lift and swing the three legs, 4-5 twist the hips.
maxspd all 200
accdec all 40

macro step
  move 1 to 300, 2 to -300
  move 3 to 400
  move 1 to 0, 2 to 0, 3 to 0
end

macro turn
  move 4 to 350, 5 to 350
  move 4 to 0, 5 to 0
end

macro turn_left
  move 4 to -350, 5 to -350
  move 4 to 0, 5 to 0
end

func report(name)
  let p = world.position()
  print("landmark", name, "at", p.x, p.y, "robot time", time(), "ms")
end

print("start at", world.here(), "heading", world.position().heading, "degrees")
print("the target lies", world.direction("origin", "target"), "at", round(world.dist("origin", "target") * 100),
  "cm: about", world.travel_time("origin", "target"), "ms of walking")

let there = world.goto("target", report)
print("light sensor over the target:", sensor(1))
let back = world.goto("origin", report)
print("out:", there)
print("back:", back)
print("total robot time:", time(), "ms")
