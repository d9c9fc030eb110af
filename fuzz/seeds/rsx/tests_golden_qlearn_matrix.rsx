# qlearn.matrix: R from the paper's matrix, -1 (or nil) for "no door".
import qlearn

let states = ["A", "B", "C", "D", "E", "F"]
let R = qlearn.matrix(states, [
  [-1, -1, -1, -1,  0,  -1],
  [-1, -1, -1,  0, -1, 100],
  [-1, -1, -1,  0, -1,  -1],
  [-1,  0,  0, -1,  0,  -1],
  [ 0, -1, -1,  0, -1, 100],
  [-1,  0, -1, -1,  0, 100]
])
let doors = {"A": ["E"], "B": ["D", "F"], "C": ["D"], "D": ["B", "C", "E"], "E": ["A", "D", "F"], "F": ["B", "E", "F"]}
print(R == qlearn.rooms(doors, "F"))
print(qlearn.table(R))

# nil also means no action; other rewards (floats, negatives) are kept.
let M = qlearn.matrix(["s", "t"], [[nil, -5.5], [2, 10]])
print(M)
