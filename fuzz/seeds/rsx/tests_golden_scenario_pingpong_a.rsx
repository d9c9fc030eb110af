# Sends numbered pings and counts the pongs (see pingpong.toml).
import msg
for i = 1 to 3 do
  msg.send("b", "ping", i)
  let m = msg.expect("b", "pong", 1000)
  print("pong", m.data, "at", time())
  move 1 by 100
end
msg.send("b", "bye")
