# I20: unlike Rascal, rsx can call a macro named movearm (word boundaries).
# rsx: --target emit
macro movearm; move 1 to 100; end
movearm
