# Unknown landmarks are errors that list the known ones.
import world
try
  print(world.dist("origin", "moon"))
catch e
  print(e)
end
world.goto("target")
