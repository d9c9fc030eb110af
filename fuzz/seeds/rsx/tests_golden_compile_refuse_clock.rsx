# rsx: compile
# Reading the robot clock is refused too.
while time() < 1000 do
  move 1 by 10
end
