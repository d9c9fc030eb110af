# A library file for lang/import_file.rsx (not a case itself: its name does
# not end in .rsx). Its top-level definitions are imported.
const REACH = 800
func clamp(x) return max(-REACH, min(REACH, x)) end
macro park; move all to 0; end
print("arm library loaded")
