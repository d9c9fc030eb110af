# rsx: compile
# Plain macros may call plain macros; each is defined once, in order of use.
macro left;  move 1 to -700; end
macro right; move 1 to 700;  end
macro sweep; left; right; end
sweep 3
left
