# Assignment works on names, list indexes (negative from the end), map
# indexes and fields, and on nested places.
let n = 1
n = n * 10
print(n)
let l = [1, 2, 3]
l[0] = "first"
l[-1] = "last"
print(l)
let m = {"k": 1}
m["k"] = 2
m["new"] = 3
m.field = 4
print(m)
let grid = [[0, 0], [0, 0]]
grid[1][0] = 7
print(grid)
let robot = {arm: {angle: 0}, log: []}
robot.arm.angle = 45
robot.log = [1]
robot.log[0] = "moved"
print(robot)
