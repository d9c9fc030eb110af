# synchronize(ms) waits until time() + ms has passed (robot time; a float
# is rounded). synchronize(robot, ms) needs the message hub. Errors:
# negative times, non-numbers.
print(time())
synchronize(100)
print(time())
synchronize(0)
synchronize(2.5)
print(time())
try synchronize("arm", 100) catch e; print(e) end
try synchronize("soon") catch e; print(e) end
synchronize(-1)
