# rsx: check
# The file ends inside a list of functions: one error (the `end` of the
# first function is not reported as misplaced).
let fs = [func () return 1 end, func (x)
  return x
