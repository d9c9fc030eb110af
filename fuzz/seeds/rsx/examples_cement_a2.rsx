# A2 — the mixer. It offers the task `mix` (any mixing time in ms) and
# mixes whenever A1 starts it, until the stop command.
import msg

msg.offer({mix: nil})
let mixed = 0
while true do
  let m = msg.recv(60000)
  if m == nil then
    error("no work and no stop for a minute")
  elseif m.kind == "stop" then
    break
  elseif m.kind == "task_start" and m.data.robot == msg.name() and m.data.type == "mix" then
    # Stir for the given time: full sweeps of the paddle, then rest.
    let t = m.data.id
    let until = time() + t
    maxspd 1 400
    while time() + 1800 <= until do
      move 1 to 1000
      move 1 to -1000
    end
    move 1 to 0
    synchronize(max(0, until - time()))
    mixed = mixed + 1
    msg.task_complete(t, "mix")
  end
end
print("mixed", mixed, "batches")
