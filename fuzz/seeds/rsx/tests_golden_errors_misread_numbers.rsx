# rsx: check
# A dot after a number: the error is at the token after it, in the middle
# of the file (not "end of input"), with a hint about numbers or ranges.
for i in 1..3 do print(i) end
print(1.)
print(1.5.2)
let m = {a: 1}
print(m.)
