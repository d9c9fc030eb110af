# The other end of msg_recv.rsx: 20 000 messages of two kinds, then it
# waits for the answer.
import msg
winsock()
for i = 1 to 20000 do
  if i % 4 == 0 then msg.send("R", "tick", i) else msg.send("R", "ping", i) end
end
let d = msg.expect("R", "done", 60000)
