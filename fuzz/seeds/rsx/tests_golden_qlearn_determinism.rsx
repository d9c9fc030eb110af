# rsx: --seed 7
# Training draws from a ChaCha8 generator seeded by --seed: the n-th call
# of train uses stream n, so every run of this program prints the same
# numbers, and two calls in one program differ.
import qlearn

let doors = {"A": ["E"], "B": ["D", "F"], "C": ["D"], "D": ["B", "C", "E"], "E": ["A", "D", "F"], "F": ["B", "E", "F"]}
let R = qlearn.rooms(doors, "F")
let Q1 = qlearn.train(R, "F", 0.8, 4)
let Q2 = qlearn.train(R, "F", 0.8, 4)
print(Q1.seed, Q1.stream, Q1.q)
print(Q2.seed, Q2.stream, Q2.q)
print("the two calls differ:", Q1.q != Q2.q)
# Other random draws do not change what train learns: stream 3 is stream 3.
print(random(1, 6), random(1, 6))
let Q3 = qlearn.train(R, "F", 0.8, 4)
print(Q3.stream, Q3.q)
