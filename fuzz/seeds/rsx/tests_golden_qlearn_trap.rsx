# Without max_steps, training refuses rooms where an episode could walk
# forever (here nothing leads out of "cellar").
import qlearn

let R = qlearn.rooms({"hall": ["cellar", "exit"], "cellar": ["cellar"], "exit": []}, "exit")
let Q = qlearn.train(R, "exit", 0.8, 100)
