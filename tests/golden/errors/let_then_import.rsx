# rsx: check
# The same declaration above the import: the same error.
let count = 99
import "import_lib/counter.inc"
