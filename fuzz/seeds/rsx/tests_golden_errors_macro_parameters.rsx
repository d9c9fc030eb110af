# rsx: check
# Rascal macros take no parameters: the parameter list is the error (not
# an unknown command `n` and an undeclared `n`), with a hint to use func.
macro wave(n)
  move 1 to n
end
wave(2)
