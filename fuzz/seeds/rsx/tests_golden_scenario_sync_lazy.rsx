# Starts a task it never completes (see sync_fault.toml).
import msg
msg.task_start("mix", "mixer")
synchronize(60000)
