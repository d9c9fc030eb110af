# rsx: check
# Other languages' spellings of `elseif` get a hint.
let x = 1
if x > 1 then print(1) elsif x < 1 then print(2) end
if x > 1 then
  print(1)
elif x < 1 then
  print(2)
end
