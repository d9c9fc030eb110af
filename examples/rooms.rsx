# The seed paper's evacuation game (section 3): agent A3 stands in one of
# the rooms A-E of a building and learns, by Q-learning, the way outside
# (F). Each room is a state, going through a door is an action; a door
# into F is worth 100, any other door 0. After training, the learned map
# is saved where the other robots can load it, and drawn.
#
#   rsx run examples/rooms.rsx            # writes into out/ (the repository has one)
#   rsx run examples/rooms.rsx -- maps    # writes into maps/
#
# writes rooms.qmap.json (the shared map) and rooms.svg (the policy drawing)
# into the folder given as its argument, or out/ (`-- .`: the current one).

import qlearn

# Which rooms each room has a door to (both directions are listed; F, the
# outside, is the goal and keeps its self-loop).
let doors = {
  "A": ["E"],
  "B": ["D", "F"],
  "C": ["D"],
  "D": ["B", "C", "E"],
  "E": ["A", "D", "F"],
  "F": ["B", "E", "F"]
}
const GOAL = "F"

let R = qlearn.rooms(doors, GOAL)
print("Reward matrix R (0: a door, 100: a door to the outside, -: no door)")
print(qlearn.table(R))
print()

# The paper's algorithm with alpha = 0.8: random start room per episode,
# random doors until outside, Q(s,a) = R(s,a) + 0.8 * max Q(next, .).
let Q = qlearn.train(R, GOAL, 0.8, 1000)
print("Learned Q after", Q.episodes, "episodes (alpha", str(Q.alpha) + ", seed", str(Q.seed) + ")")
print(qlearn.table(Q))
print()
print("Normalized Q (percent of the largest value)")
print(qlearn.table(qlearn.normalize(Q)))
print()

print("From room C, the agent's start:", qlearn.route(Q, "C", GOAL))
print()
print("Evacuation route from every room:")
for room in R.states do
  print("  " + room + ": " + qlearn.route(Q, room, GOAL))
end
print()

# The learned map is shared: save it (atomically) for the other robots,
# then load it back as they would, checked against the same rooms.
let dir = "out/"
if len(args()) > 0 then dir = args()[0] + "/" end
qlearn.save(Q, dir + "rooms.qmap.json")
qlearn.to_svg(Q, dir + "rooms.svg")
let shared = qlearn.load(dir + "rooms.qmap.json", R)
assert(shared == Q, "the shared map differs from the learned one")
print("Saved the shared map to " + dir + "rooms.qmap.json and the policy drawing to " + dir + "rooms.svg")
print("Route from C on the shared map:", qlearn.route(shared, "C", GOAL))
