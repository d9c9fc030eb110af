# rsx: check
# A func or macro name may be defined only once per file (Rascal silently
# kept the first); the report points at both definitions.
func travel() end
macro nod; end
func travel() end
macro nod; end
func wave() end
macro wave; end
let nod = 3
