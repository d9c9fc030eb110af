# rsx: check
# A macro takes no arguments: `lower(2)` is an error, not two runs; the
# repeat count goes after a space (`lower 2`, or `lower (n + 1)` with a
# computed count), and `lower()` runs it once.
macro lower
  move 1 by -100
end
let n = 1
lower 2
lower (n + 1)
lower()
lower(2)
