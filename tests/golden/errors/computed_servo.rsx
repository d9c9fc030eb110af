# rsx: check
# A servo list item is a primary expression: `move i+1 to 0` ends the list
# at `i`, and the hint says to put a computed servo in parentheses.
let i = 1
move i+1 to 0
jump 1, i*2 by 5
