# sensor(n) reads sensor n of the robot (the Classic pod has 8; a robot
# outside any arena reads 0). Errors: sensors outside the pod, non-int numbers.
for n = 1 to 8 do push([], sensor(n)) end
print(sensor(1), sensor(8))
try sensor(0) catch e; print(e) end
try sensor("1") catch e; print(e) end
sensor(9)
