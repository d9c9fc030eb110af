# Offers `mix` with selections 1..3 and does one task (see start.toml).
import msg
msg.offer({mix: [1, 2, 3]})
let t = msg.next_task(5000)
print("task", t.type, t.id, "from", t.by)
move 1 to 500
msg.task_complete(t.id, t.type)
