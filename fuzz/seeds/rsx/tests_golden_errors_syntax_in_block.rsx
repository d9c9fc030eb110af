# A syntax error inside a block: the report points at the error and marks
# the whole construct being parsed, in one piece of the source.
let x = 1
if x > 0 then
  let = 3
end
print(func (a)
  return a +
end)
