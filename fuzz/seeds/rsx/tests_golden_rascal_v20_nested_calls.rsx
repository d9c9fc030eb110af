# rsx: --target emit
# V20: macros calling macros, repeated.
macro left;  move 1 to -700; end
macro right; move 1 to 700;  end
macro sweep; left; right; end
sweep 3                                      # nested calls
