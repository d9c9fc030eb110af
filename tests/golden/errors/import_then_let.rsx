# rsx: check
# A name an imported file defines cannot be declared again here, after the
# import as before it: order does not change the meaning.
import "import_lib/counter.inc"
let count = 99
const current = 2
