# A3 — the mobile robot. It learns the evacuation of the building by
# Q-learning (rooms A-F, goal F), waits for A1's go, then walks the learned
# route from room C through the arena, sending a position message at every
# landmark, and reports the task complete.
import msg
import qlearn
import world

# The building (the seed paper's rooms) and where each room is in the arena.
let doors = {"A": ["E"], "B": ["D", "F"], "C": ["D"], "D": ["B", "C", "E"],
  "E": ["A", "D", "F"], "F": ["B", "E", "F"]}
let place = {"A": "w4", "B": "w5", "C": "origin", "D": "w1", "E": "w6", "F": "target"}

let R = qlearn.rooms(doors, "F")
let Q = qlearn.train(R, "F", 0.8, 1000)
let route = qlearn.path(Q, "C", "F")
print("learned route:", join(route, " -> "))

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

winsock()
let go = msg.expect("A1", "go", 20000)
msg.task_start("evacuate", "walk")
msg.position(place[route[0]])
for i = 1 to len(route) - 1 do
  world.goto(place[route[i]])
  msg.position(place[route[i]])
  print("room", route[i], "reached at", world.here())
end
msg.task_complete("evacuate", "walk")
