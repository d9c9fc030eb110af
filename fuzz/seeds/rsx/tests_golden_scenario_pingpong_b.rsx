# Answers every ping after a short motion (see pingpong.toml).
import msg
while true do
  let m = msg.recv(5000)
  if m == nil or m.kind == "bye" then break end
  move 2 by 50
  msg.send(m.from, "pong", m.data * 10)
end
print("b done at", time())
