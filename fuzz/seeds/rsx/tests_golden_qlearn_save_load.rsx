# qlearn.save / qlearn.load: a round trip within one program. The file is
# written into the case's own working directory (rsx test gives every case
# a fresh one), so the source tree is never touched.
import qlearn

let doors = {"A": ["E"], "B": ["D", "F"], "C": ["D"], "D": ["B", "C", "E"], "E": ["A", "D", "F"], "F": ["B", "E", "F"]}
let R = qlearn.rooms(doors, "F")
let Q = qlearn.train(R, "F", 0.8, 200)
let file = "save_load.qmap.json"
print(qlearn.save(Q, file))
let L = qlearn.load(file)
print(L == Q)
print(L.goal, L.alpha, L.episodes, L.seed, L.stream)
print(qlearn.route(L, "C", "F"))
# Checked against R: the same states and doors.
print(qlearn.load(file, R) == Q)
# Saving again replaces the file.
let N = qlearn.normalize(Q)
qlearn.save(N, file)
print(qlearn.load(file) == N, qlearn.load(file).q["B"])
