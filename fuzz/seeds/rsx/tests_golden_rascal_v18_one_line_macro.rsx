# rsx: --target emit
# V18: a whole macro definition and its call on one line.
macro wave; move 3 to 600; move 3 to -600; end; wave 2
