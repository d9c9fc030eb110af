# rsx: --trace
# A macro of motion commands repeated with a count; motion advances robot
# time, and the trace shows each command with its start time.
macro nod
  move 2 to 300
  move 2 to -300
end
nod 2
print(pos(2), time())
