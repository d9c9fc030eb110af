# rsx: --target emit
# V17: a macro defined over several lines, run 4 times; emit expands it.
macro nod
  move 2 to 300
  move 2 to -300
end
nod 4
