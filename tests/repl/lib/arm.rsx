# A small library for the REPL's :load test.
let arm_speed = 60
func reach(p)
  maxspd 1 arm_speed
  move 1 to p
  return pos(1)
end
print("arm loaded")
