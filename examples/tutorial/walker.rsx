# The walker of docs/tutorial.md: whenever the arm asks, it walks to the
# white spot w1 for a part and brings it back to the origin.
import msg
import world
maxspd all 200
accdec all 40
macro step
  move 1 to 300, 2 to -300
  move 1 to 0, 2 to 0
end
macro turn
  move 4 to 350
  move 4 to 0
end
macro turn_left
  move 4 to -350
  move 4 to 0
end
winsock()
while true do
  let m = msg.recv(60000)
  if m == nil or m.kind == "done" then break end
  if m.kind == "fetch" then
    world.goto("w1")
    world.goto("origin")
    msg.send(m.from, "here", m.data)
  end
end
print("walked until", time(), "ms")
