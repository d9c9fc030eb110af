# A block without its `end`: the text ends inside an unfinished statement.
let x = 1
if x > 0 then
  print("open")
