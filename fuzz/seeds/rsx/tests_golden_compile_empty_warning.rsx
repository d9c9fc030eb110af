# rsx: compile
# A program that makes no robot command compiles to an empty script, with
# a warning (what it prints goes to stderr, as always with compile).
macro unused; move 1 to 100; end
print("computing only:", 6 * 7)
