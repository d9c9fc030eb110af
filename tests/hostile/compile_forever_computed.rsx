let c = 0
macro nod; c = c + 1; move 2 to 300; end
nod 0
