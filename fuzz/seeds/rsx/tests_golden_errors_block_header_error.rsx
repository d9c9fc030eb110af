# rsx: check
# An error in the first line of a block statement: its body is still
# checked, and its `end` is not reported as misplaced.
if x = 1 then
  print(1)
  y = = 2
end
print(3 +)
