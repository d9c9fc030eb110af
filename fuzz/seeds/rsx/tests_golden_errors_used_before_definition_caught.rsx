# The error names the variable (as written where it is read) and can be
# caught; once the `let` has run, the same call works.
func total() return Base + 1 end
try
  print(total())
catch e
  print("caught:", e)
end
let base = 41
print(total())
