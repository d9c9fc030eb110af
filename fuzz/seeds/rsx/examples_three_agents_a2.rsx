# A2 — the agent that waits for nobody: it sends a `tick` at fixed
# intervals so the system always makes progress (the seed paper, §3.1).
import msg

const TICKS = 6
const EVERY = 2000     # ms of robot time between ticks

winsock()
for n = 1 to TICKS do
  msg.broadcast("tick", {n: n})
  synchronize(EVERY)
end
print("sent", TICKS, "ticks")
