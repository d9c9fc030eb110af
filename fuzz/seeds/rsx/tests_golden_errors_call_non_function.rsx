# Calling something that is not a function is a run-time error.
let table = {speed: 10}
try table.speed(1) catch e; print(e) end
try table(1) catch e; print(e) end
let list = [print]
list[0]("a list item can be a function")
let x = 3
x(1)
