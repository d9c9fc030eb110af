# rsx: check
# A file with a syntax error still gets its name errors reported, but only
# for names the text declares nowhere: `total`, declared by the `let` that
# does not parse, is not reported where it is used.
let count = 1
print(cuont)
let total = (count +
print(total)
if count then
  print(missing_name)
  print(
end
