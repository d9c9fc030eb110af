# The same program as determinism.rsx under the default seed 0 learns
# other early values (the seed matters).
import qlearn

let doors = {"A": ["E"], "B": ["D", "F"], "C": ["D"], "D": ["B", "C", "E"], "E": ["A", "D", "F"], "F": ["B", "E", "F"]}
let R = qlearn.rooms(doors, "F")
let Q1 = qlearn.train(R, "F", 0.8, 4)
print(Q1.seed, Q1.stream, Q1.q)
