# qlearn.table: R or Q as a text table.
import qlearn

let R = qlearn.matrix(["start", "b", "goal"], [[-1, 0, -1], [0, -1, 100], [-1, -1, 100]])
print(qlearn.table(R))
print(qlearn.table({states: ["a", "b"], q: {"a": {"b": 12.345}, "b": {"a": 0.5, "b": 1}}}))
try
  qlearn.table([1, 2])
catch e
  print(e)
end
