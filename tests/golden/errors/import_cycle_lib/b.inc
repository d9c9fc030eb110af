# Imported by ../import_cycle.rsx, and imports it back.
import "../import_cycle.rsx"
func fb() return fa() + 1 end
fa
