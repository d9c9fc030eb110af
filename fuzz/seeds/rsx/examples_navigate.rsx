# navigate.rsx — A3 learns its way across the arena by Q-learning, then
# walks the learned path (the seed paper, sections 3 and 5.1).
#
#   rsx run examples/navigate.rsx --virtual-time
#
# States are the arena's landmarks. From a landmark the robot can walk
# straight to any other within LEG metres whose leg keeps clear of the
# other white spots. Stepping onto a white spot (an obstacle) costs
# PENALTY; reaching the black target is worth 100 (the goal keeps its
# self-loop, as in the rooms game). After training, the greedy path is
# walked with the gait macros and each landmark is reported.
import world
import qlearn

const LEG = 0.9
const PENALTY = -20
const GOAL = "target"

# The walker's gait (see walker.rsx).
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

let states = world.landmarks()
let rows = []
for s in states do
  let row = []
  for t in states do
    let reward = nil
    if t == GOAL and s == GOAL then
      reward = 100
    elseif s != t and s != GOAL and world.dist(s, t) <= LEG and world.clear(s, t) then
      if t == GOAL then
        reward = 100
      elseif world.landmark(t).kind == "white" then
        reward = PENALTY
      else
        reward = 0
      end
    end
    push(row, reward)
  end
  push(rows, row)
end
let R = qlearn.matrix(states, rows)
let Q = qlearn.train(R, GOAL, {alpha: 0.8, episodes: 3000, max_steps: 50})
print("Normalized Q (percent of the largest value):")
print(qlearn.table(qlearn.normalize(Q)))

let path = qlearn.path(Q, "origin", GOAL)
print("learned path:", join(path, " -> "))
let total = 0
for i = 1 to len(path) - 1 do
  total = total + world.travel_time(path[i - 1], path[i])
end
# world.travel_time is the straight leg at the arena's speed: it leaves out
# the turns, and the robot turns only clockwise, 15 degrees a turn.
print("straight-line walking time (turns not counted):", total, "ms")

for i = 1 to len(path) - 1 do
  world.goto(path[i])
  print("reached", path[i], "at", time(), "ms; light", sensor(1))
end
print("at the target:", world.here() == GOAL)
