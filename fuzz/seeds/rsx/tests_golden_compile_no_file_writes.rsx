# rsx: compile
# Compiling produces the script and nothing else: a file write is refused
# like a sensor read, at the first write.
import qlearn
move 1 to 100
let R = qlearn.rooms({"A": ["B"], "B": []}, "B")
let Q = qlearn.train(R, "B", 0.8, 5)
qlearn.save(Q, "q.json")
move 1 to 200
