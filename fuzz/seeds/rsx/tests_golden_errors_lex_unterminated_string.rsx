# A string must close on its own line.
print("no closing quote)
