# rsx: check
# Importing a file that does not exist, or one that defines a name this
# file defines too, is an error before anything runs.
import "../lang/import_lib/no_such_file.inc"
func clamp(x) return x end
import "../lang/import_lib/arm.inc"
