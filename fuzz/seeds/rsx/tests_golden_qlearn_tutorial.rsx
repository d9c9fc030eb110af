# The paper's rooms with alpha 0.8 converge to the table of the published
# 6-room Q-learning tutorial (Teknomo): normalized, 100 on the goal's
# self-loop and the doors into the goal, then 80, 64 and 51 further off.
import qlearn

let doors = {"A": ["E"], "B": ["D", "F"], "C": ["D"], "D": ["B", "C", "E"], "E": ["A", "D", "F"], "F": ["B", "E", "F"]}
let R = qlearn.rooms(doors, "F")
let Q = qlearn.train(R, "F", 0.8, 1000)
let N = qlearn.normalize(Q)

# The tutorial's normalized Q: rows are the current room, columns the next
# one, in the order A..F; 0 where there is no door.
let tutorial = [
  [0, 0, 0, 0, 80, 0],
  [0, 0, 0, 64, 0, 100],
  [0, 0, 0, 64, 0, 0],
  [0, 80, 51, 0, 80, 0],
  [64, 0, 0, 64, 0, 100],
  [0, 80, 0, 0, 80, 100]
]
let checked = 0
for i = 0 to 5 do
  for j = 0 to 5 do
    let s = R.states[i]
    let t = R.states[j]
    let got = 0
    if has(N.q[s], t) then
      got = N.q[s][t]
    end
    assert(got == tutorial[i][j], s + " -> " + t + ": " + str(got) + ", the tutorial has " + str(tutorial[i][j]))
    checked = checked + 1
  end
end
print("all", checked, "entries agree with the tutorial")
print(qlearn.table(N))
# The raw values approach 500, 400, 320 and 256.
print(round(Q.q["F"]["F"]), round(Q.q["A"]["E"]), round(Q.q["B"]["D"]), round(Q.q["D"]["C"]))
