# rsx: check
# A standard module used without `import`: the hint says how to import it.
let R = qlearn.rooms({"A": ["B"]}, "B")
print(msg.name())
world.goto("x")
