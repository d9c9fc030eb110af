# Only \n \t \r \0 \" and \\ are escapes.
print("C:\path")
