# A library for errors/imported_syntax_error.rsx, with a syntax error.
func helper(x)
  return x +
end
let ok = [1, 2
