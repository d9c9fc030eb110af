# A1 — the stationary arm. It waits for a message from A2 before it starts,
# does its task (one spoonful into the container), then tells A3 to go and
# waits for A3's evacuation to complete within the calculated time.
import msg
import world

maxspd all 120
accdec all 30

macro spoon
  move 1 to -900
  move 2 to -600, 3 to 500
  move 2 to 0, 3 to 0
  move 1 to 900
  move 4 to 600
  move 4 to 0
end

winsock()
let tick = msg.expect("A2", "tick", 3000)
print("A2 is alive (tick", str(tick.data.n) + "): starting")
msg.task_start("spoon", "pour")
spoon
msg.task_complete("spoon", "pour")

# The calculated time for A3: its walking time along the evacuation
# route, with room for turning.
let route = ["origin", "w1", "w5", "target"]
let limit = 0
for i = 1 to len(route) - 1 do
  limit = limit + world.travel_time(route[i - 1], route[i])
end
limit = limit * 3
msg.send("A3", "go", {from: "C", limit_ms: limit})
print("told A3 to evacuate; waiting up to", limit, "ms")
let done = synchronize("A3", limit)
print("A3 is out:", done.id)
