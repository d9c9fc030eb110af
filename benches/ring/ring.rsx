# One robot of a ring: it waits for the token from the robot before it,
# moves, and passes the token on.
import msg
let me = int(args()[0])
let n = int(args()[1])
if me > 0 then
  let m = msg.recv(10000000)
  if m == nil then error("no token") end
end
move 1 to 100 * (me % 5)
if me + 1 < n then
  msg.send("R" + str(me + 1), "token", me)
else
  msg.broadcast("done", me)
  print("the token went round", n, "robots in", time(), "ms")
end
