# rsx: --target emit
# V24: spaces after commas are allowed; the canonical list has none.
accel 1, 2 100                               # spaces after commas allowed
