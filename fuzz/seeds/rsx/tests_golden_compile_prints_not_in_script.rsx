# rsx: compile
# What the program prints goes to stderr, not into the script.
print("planning", 2, "moves")
move 1 to 1
move 1 to 2
