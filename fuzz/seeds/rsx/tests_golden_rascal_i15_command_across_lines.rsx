# I15: a command cannot span lines: "move 1" lacks to/by, "to 200" is not a
# statement; both lines are reported.
move 1
  to 200
