# Waits for a `ready` that never comes: warning after the calculated time,
# a second wait, then task_failure and halt (see fault.toml).
import msg
print("waiting for quiet's ready")
let m = msg.expect("quiet", "ready", 1500)
print("never printed")
