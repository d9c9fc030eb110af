# rsx: compile
# The same for the clock: `try` cannot catch the refusal of `time()`.
move 1 to 100
let t = 0
try t = time() catch e t = 500 end
move 1 to t
