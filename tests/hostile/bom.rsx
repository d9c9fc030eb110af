print("a file with a byte order mark")
