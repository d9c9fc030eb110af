# I3: Rascal refuses wait 1.5 (101); in rsx a wait value is an expression and a
# float is rounded like every motion value (halves away from zero): 2 tenths.
# rsx: --trace
wait 1.5
print(time())
