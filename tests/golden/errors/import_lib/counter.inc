# A library file for errors/import_then_let.rsx: a variable and a function
# that reads it.
let count = 1
func current() return count end
