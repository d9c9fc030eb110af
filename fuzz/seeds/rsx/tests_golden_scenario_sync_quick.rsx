# Does a short task and reports it (see sync_fault.toml).
import msg
msg.task_start("pour", "arm")
move 1 to 1000
msg.task_complete("pour", "arm")
