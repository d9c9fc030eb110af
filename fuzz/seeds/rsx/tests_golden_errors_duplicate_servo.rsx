# A servo may appear only once in a command, also across groups and with
# `all`; the command is refused as a whole (servo 1 does not move).
try move 1, 2, 1 to 0 catch e; print(e) end
try move all to 0, 2 by 5 catch e; print(e) end
move 1 to 300, 1 by 5
print(pos(1))
