# rsx: compile
# A refused read ends the compilation even inside `try`: catching it would
# let the program move differently from the same program run.
let t = 0
try t = sensor(1) catch e t = 500 end
move 1 to t
