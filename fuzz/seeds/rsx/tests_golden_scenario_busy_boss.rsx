# Starts two jobs on the worker, one right after the other (see busy.toml).
import msg
winsock()
synchronize(100)
start("worker", "job", 1)
synchronize(200)
start("worker", "job", 2, 5000)
print("job 2 started at", time())
print("done:", synchronize("worker", 5000).id, "at", time())
