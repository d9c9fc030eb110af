# let declares a variable (block scope), const a constant; `let x` alone is nil;
# a block's `let` shadows the outer name only inside the block.
let speed = 80
speed = speed + 10
print(speed)
const HOME = 0
print(HOME + 1)
let empty
print(empty)
let x = "outer"
if true then
  let x = "inner"
  print(x)
end
print(x)
let x = "declared again"
print(x)
