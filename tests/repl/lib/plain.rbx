macro up
  move 1 by 100
end
up 2
