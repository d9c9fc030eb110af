# The arm of docs/tutorial.md: it asks the walker for a part, waits for it
# to arrive (at most 20 s of robot time), and puts it away.
import msg
winsock()
for n = 1 to 2 do
  msg.send("walker", "fetch", n)
  let m = msg.expect("walker", "here", 20000)
  move 1 to -900: move 1 to 0
  print("stored part", m.data, "at", time(), "ms")
end
msg.send("walker", "done")
