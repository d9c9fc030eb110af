# rsx: check
# The file ends inside the else branch: one error, at the end of the text
# (the else is not reported as misplaced).
if 1 then
  print(2)
else
