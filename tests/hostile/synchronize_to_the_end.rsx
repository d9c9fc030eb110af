synchronize(9223372036854775807)
synchronize(1)
print(time())
