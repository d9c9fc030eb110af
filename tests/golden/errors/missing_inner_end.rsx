# rsx: check
# A missing `end` is reported at the block that lacks it (found by the
# indentation of the `end` that was taken for it), not at the end of the
# file.
let x = 1
if x then
  while x < 3 do
    x = x + 1
  if x == 3 then
    print(x)
end
print("done")
