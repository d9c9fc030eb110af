# synchronize(ms) lets robot time pass without motion.
synchronize(250)
print(time())
synchronize(0)
print(time())
