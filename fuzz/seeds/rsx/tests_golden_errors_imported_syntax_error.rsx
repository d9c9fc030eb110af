# rsx: check
# Syntax errors in an imported file are reported also when the importing
# file has syntax errors of its own.
import "import_lib/broken.inc"
let x = (1 +
print(x)
