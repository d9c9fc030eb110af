# rsx: check
# A cycle among imported files (c imports d imports e imports c) is
# reported once, at the import that closes it.
import "import_cycle_lib/c.inc"
print(fc())
