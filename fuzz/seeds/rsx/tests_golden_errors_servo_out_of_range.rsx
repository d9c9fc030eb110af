# Servo numbers outside the pod (Classic: 1..6) are run-time errors that
# point at the list item; a computed servo number is written `(i + 1)`.
for i = 0 to 6 do
  move (i + 1) to 10
  print("servo", i + 1, pos(i + 1))
end
