import msg
let m = msg.recv(1000)
print("got", m.kind, "from", m.from)
synchronize(500)
print("still running at", time())
