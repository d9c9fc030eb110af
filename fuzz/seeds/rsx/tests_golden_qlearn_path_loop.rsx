# An untrained (all zero) Q has no path to the goal: a clear run-time
# error with a hint, exit code 1.
import qlearn

let R = qlearn.rooms({"A": ["B"], "B": ["A", "C"], "C": []}, "C")
let Q = qlearn.train(R, "C", 0.8, 0)
print(qlearn.path(Q, "A", "C"))
