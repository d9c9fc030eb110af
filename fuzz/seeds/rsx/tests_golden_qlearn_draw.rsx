# qlearn.to_dot and qlearn.to_svg: the policy as a graph (best actions
# bold, every arrow labelled with its normalized value).
import qlearn

let R = qlearn.rooms({"A": ["B"], "B": ["A", "C"], "C": ["B"]}, "C")
let Q = qlearn.train(R, "C", 0.5, 200)
print(qlearn.table(qlearn.normalize(Q)))
print(qlearn.to_dot(Q))
let svg = qlearn.to_svg(Q, "data/draw.svg")
print(svg)
# Names are escaped in both.
let W = {states: ["<in>", "\"out\""], goal: "\"out\"", q: {"<in>": {"\"out\"": 1.0}}}
print(qlearn.to_dot(W))
print(has(qlearn.to_svg(W), "&lt;in&gt;"), has(qlearn.to_svg(W), "<in>"))
# Places: each state at [column, row] of a grid (96 px apart); no file.
let G = qlearn.train(qlearn.rooms({"a": ["b"], "b": ["a"]}, "b"), "b", 0.5, 20)
print(qlearn.to_svg(G, nil, {"a": [0, 0], "b": [1, 0.5]}))
