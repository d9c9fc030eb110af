# rsx: --target emit
# V3: a servo list joined by commas, then a relative move; ';' separates.
move 1,2,3 to 0; move 4 by -250
