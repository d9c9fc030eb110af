# qlearn.rooms: R from a door map. Doors are worth 0, doors into the goal
# 100, and the goal always gets its self-loop; states keep names and order.
import qlearn

let R = qlearn.rooms({"A": ["E"], "B": ["F", "D", "D"], "C": ["D"], "D": ["B", "C", "E"], "E": ["A", "D", "F"], "F": ["B", "E"]}, "F")
print(R)
print(R.states)
print(R.r["B"])
print(qlearn.table(R))

# Names are any strings and keep their order (not sorted).
let S = qlearn.rooms({"hall": ["kitchen", "exit"], "kitchen": ["hall"], "exit": []}, "exit")
print(S.states, S.r)
# A room with no doors at all, and a goal nobody reaches, are allowed.
print(qlearn.rooms({"x": [], "y": []}, "y"))
