# The arm of docs/tutorial.md: it carries a part from each bin to the next.
# Servo 1 turns the base, servo 2 lifts the arm, servo 6 is the gripper.
macro grab
  move 6 to 800          # open the gripper
  move 2 to -600         # lower the arm
  move 6 to -300         # close it on the part
  move 2 to 0            # lift
end

macro release
  move 2 to -600
  move 6 to 800
  move 2 to 0
end

let bins = [-900, 0, 900]    # where the base points for each bin
for i = 0 to len(bins) - 2 do
  move 1 to bins[i]
  grab
  move 1 to bins[i + 1]
  release
  print("moved a part from bin", i, "to bin", i + 1)
end
