# `for ... to` with a value that is not a number: the message names the
# part at fault (no step was written, so it does not mention one).
for i = 1 to "x" do print(i) end
