# The smallest program: print joins its arguments with single spaces.
print("hello", "robot", 42, 2.0, nil, true)
