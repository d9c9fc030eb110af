# rsx: compile
# ... and for a file write.
import qlearn
let q = qlearn.train([[0, 1], [1, 100]], 1, 0.8, 10)
try qlearn.save(q, "q.json") catch e print("caught") end
move 1 to 100
