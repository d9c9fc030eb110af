# Plain Rascal writes `wait +2` and `nod +2` (twice); rsx reads a unary `+`
# as the number itself, and `name +N` at the start of a line as a repeat.
# rsx: --trace
macro nod
  move 2 by 100
end
wait +2
nod +2
let x = 5
x +1                # a variable: an addition, as `x -1` is a subtraction
print(+3, -+4, 2 + +1, pos(2))
