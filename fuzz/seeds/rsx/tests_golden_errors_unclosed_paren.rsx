# rsx: check
# An unclosed `(` ends at the line where a new statement starts: the rest
# of the file is checked as usual and every error is reported.
func f(a, b
  return a + b
end
print(f(1, 2)
let y = = 2
print(y)
