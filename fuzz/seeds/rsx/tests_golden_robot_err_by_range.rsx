# A relative move past the limit is refused and the servo stays where it was.
move 1 to 1300
try
  move 1 by 200
catch e
  print(e)
end
print(pos(1))
