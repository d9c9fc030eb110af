# qlearn.path (greedy, stops at the goal), qlearn.best and qlearn.route.
import qlearn

let doors = {"A": ["E"], "B": ["D", "F"], "C": ["D"], "D": ["B", "C", "E"], "E": ["A", "D", "F"], "F": ["B", "E", "F"]}
let R = qlearn.rooms(doors, "F")
let Q = qlearn.train(R, "F", 0.8, 1000)
for room in R.states do
  print(room, qlearn.path(Q, room, "F"), qlearn.best(Q, room))
end
# On a tie (D -> B and D -> E are both 80) the first in state order wins.
print(qlearn.best(Q, "D"))
print(qlearn.route(Q, "C", "F"))
# The goal itself: a path of one state.
print(qlearn.path(Q, "F", "F"))
# Any state can be the target of a path, if the policy passes through it.
print(qlearn.path(Q, "C", "D"))
# A hand-made Q: best of a state with no actions is nil.
let H = {states: ["x", "y"], q: {"x": {"y": 1}, "y": {}}}
print(qlearn.best(H, "y"), qlearn.best(H, "x"), qlearn.path(H, "x", "y"))
