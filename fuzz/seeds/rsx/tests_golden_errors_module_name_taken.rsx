# rsx: check
# A module name is taken by the module: a variable of that name before or
# after the import is an error, not a silent shadow.
let qlearn = 1
import qlearn
import world
let world = 2
func msg() end
import msg
