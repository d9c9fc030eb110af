# rsx: compile
# Computation is evaluated, loops unrolled and functions inlined.
func arc(servo, first, last, by_step)
  for p = first to last step by_step do
    move servo to p
  end
end
const N = 2
for i = 1 to N do
  arc(i, -200, 200, 200)
end
maxspd all 40 + 10
