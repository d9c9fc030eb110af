# The matrix form must be square.
import qlearn

let R = qlearn.matrix(["A", "B", "C"], [[-1, 0, 100], [0, -1], [-1, -1, 100]])
