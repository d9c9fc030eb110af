# rsx: check
# A bracket left open at the end of a line, with a name starting the next:
# the error points at the bracket.
let a = (1 + 2
print(a)
let l = [1, 2
print(l)
