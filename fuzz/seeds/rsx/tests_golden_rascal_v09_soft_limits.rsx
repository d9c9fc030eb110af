# rsx: --target emit
# V9: soft limits; a negative value directly after the servo list.
minpos 4 -1000; maxpos 4 1000
