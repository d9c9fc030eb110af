# time(): ms of robot time since the start: 0 at first, advanced by motion
# (a move of servo 1 by 1000 takes 700 ms), wait (tenths of a second) and
# synchronize; plain computation takes no robot time.
print(time())
let x = 0
for i = 1 to 1000 do x = x + i end
print(time())
move 1 to 1000
print(time())
wait 5
print(time())
synchronize(25)
print(time(), type(time()))
