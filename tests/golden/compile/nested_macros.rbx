macro sweep
left
right
end
macro left
move 1 to -700
end
macro right
move 1 to 700
end
sweep 3
left
