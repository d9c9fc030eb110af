# A3 — the mobile robot. It learns the arena (landmarks as states, white
# spots as obstacles, the black target as goal), offers the task `carry`,
# and carries each batch from the origin to the target along the learned
# path and back, reporting every landmark, until the stop command.
import msg
import qlearn
import world

maxspd all 200
accdec all 40
macro step
  move 1 to 300, 2 to -300
  move 3 to 400
  move 1 to 0, 2 to 0, 3 to 0
end
macro turn
  move 4 to 350, 5 to 350
  move 4 to 0, 5 to 0
end

# Learn the way: legs up to 0.9 m that keep clear of other white spots;
# stepping on a white spot costs 20.
let states = world.landmarks()
let rows = []
for s in states do
  let row = []
  for t in states do
    let r = nil
    if s == "target" and t == "target" then
      r = 100
    elseif s != t and s != "target" and world.dist(s, t) <= 0.9 and world.clear(s, t) then
      if t == "target" then
        r = 100
      elseif world.landmark(t).kind == "white" then
        r = -20
      else
        r = 0
      end
    end
    push(row, r)
  end
  push(rows, row)
end
let Q = qlearn.train(qlearn.matrix(states, rows), "target", {alpha: 0.8, episodes: 2000, max_steps: 50})
let out = qlearn.path(Q, "origin", "target")
print("learned path:", join(out, " -> "))

func walk(path)
  for i = 1 to len(path) - 1 do
    world.goto(path[i])
    msg.position(path[i])
  end
end

let back = []
for i = len(out) - 1 to 0 step -1 do push(back, out[i]) end

msg.offer({carry: ["target"]})
let trips = 0
while true do
  let m = msg.recv(120000)
  if m == nil then
    error("no work and no stop for two minutes")
  elseif m.kind == "stop" then
    break
  elseif m.kind == "task_start" and m.data.robot == msg.name() then
    walk(out)
    walk(back)
    trips = trips + 1
    msg.task_complete(m.data.id, "carry")
  end
end
print("carried", trips, "batches")
