# rsx: check
# Two files that import each other: one error, at the import that closes
# the cycle, naming the chain (and none for the names the cut import would
# have brought).
import "import_cycle_lib/b.inc"
func fa() return 1 end
print(fb())
