wait 1e17
print(time())
