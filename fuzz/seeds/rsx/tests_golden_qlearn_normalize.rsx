# qlearn.normalize: percent of the largest absolute value, rounded to the
# nearest int, halves away from zero; the rest of Q is kept.
import qlearn

let Q = {states: ["a", "b", "c"], goal: "c", q: {"a": {"b": 200.0, "c": 1.0}, "b": {"a": -1.0, "c": 101.0}, "c": {"c": 0.0}}, alpha: 0.5}
let N = qlearn.normalize(Q)
print(N)
print(type(N.q["a"]["b"]))
# An all-zero table stays zero (no division by zero).
print(qlearn.normalize({states: ["a"], q: {"a": {"a": 0.0}}}).q)
# Normalizing twice changes nothing.
print(qlearn.normalize(N) == N)
