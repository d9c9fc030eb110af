# rsx: --trace
# jump has no profile: the servo slews at the pod's jump speed (6000 units/s).
jump 1 to 1200
print(time())
jump 1 by -600, 2 to 600
print(time(), pos(1), pos(2))
