# rsx: compile
# A macro whose body is plain Rascal stays a macro; repeats become `name N`.
macro nod
  move 2 to 300
  move 2 to -300
end
nod 4
move 2 to 0
nod
