# I19: Rascal's host ran `nod  2` (two spaces) once; rsx reads the count as
# an expression whatever the spacing and runs it twice (not an error).
# rsx: --target emit
macro nod; move 2 to 300; move 2 to -300; end
nod  2
