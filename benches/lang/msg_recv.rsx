# A message-handling loop through msg: take 20 000 messages from the hub
# (sent by msg_send.rsx), count them by kind, and answer when done.
import msg
winsock()
let counts = {}
let n = 0
while n < 20000 do
  let m = msg.recv(20000)
  if m == nil then break end
  if has(counts, m.kind) then counts[m.kind] = counts[m.kind] + 1 else counts[m.kind] = 1 end
  n = n + 1
end
msg.send("S", "done", n)
print(n, counts["ping"], counts["tick"])
