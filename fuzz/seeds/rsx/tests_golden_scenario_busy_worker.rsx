# Does each job it is given in one second (see busy.toml).
import msg
winsock()
msg.offer({job: nil})
while true do
  let t = msg.next_task(3000)
  if t == nil then break end
  msg.task_start(t.id, t.type)
  synchronize(1000)
  msg.task_complete(t.id, t.type)
end
