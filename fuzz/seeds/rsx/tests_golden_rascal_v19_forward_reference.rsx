# rsx: --target emit
# V19: a macro may be called above its definition.
greet 2                                      # forward reference is fine
macro greet
  move 1 to 200; wait 3; move 1 to 0
end
