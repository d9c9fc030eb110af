# A missing map key is an error, through a field or an index (check with
# `has` first); assignment adds the key.
let m = {speed: 1, "Name": "arm"}
try print(m.name) catch e; print(e) end
try print(m["speed2"]) catch e; print(e) end
try print(m[1]) catch e; print(e) end
print(has(m, "speed"), has(m, "name"), has(m, "Name"))
m.extra = 2
print(m.extra)
print(m.sped)
