macro sway; move 1 to 500; move 1 to -500; end
sway 0
