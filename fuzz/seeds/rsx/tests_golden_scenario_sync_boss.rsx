# Waits for quick's task (it comes) and for lazy's (it never does); see
# sync_fault.toml.
import msg
let done = synchronize("quick", 2000)
print("quick finished", done.id, "at", time())
synchronize("lazy", 1000)
print("never printed: the halt stops this robot")
