# A macro reached again while it runs is an error, as in Rascal (513),
# even when the loop goes through a function the resolver cannot follow.
macro a
  move 1 by 10
  sneaky()
end
func sneaky()
  a
end
a
