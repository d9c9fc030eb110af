# rsx: check
# Words of other languages (and a misspelt `for`) start a function, a
# variable or a loop as meant, with one error each; a word of rsx cannot
# be a name; `null` is `nil`; `l.0` is `l[0]`.
function f(x) return x end
def g(x)
  return x
end
var total = 0
fro i = 1 to 3 do total = total + i end
let move = 5
func wait() end
func h(if, end) end
let l = [1]
print(l.0)
let nothing_here = null
