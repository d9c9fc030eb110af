# rsx: check
# `else if` opens an `if` inside the `else`, which needs its own `end`:
# the error points at it and says `elseif`.
let x = 2
if x == 1 then
  print(1)
else if x == 2 then
  print(2)
end
