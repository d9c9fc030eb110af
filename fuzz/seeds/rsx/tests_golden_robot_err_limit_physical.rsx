# Limits must stay inside the physical range 800..5400 (relative to p0pos).
maxpos 1 2500
