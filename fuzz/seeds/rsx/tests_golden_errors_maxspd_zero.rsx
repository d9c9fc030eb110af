# maxspd, accel, decel and accdec take 1..10000; 0 is out of range.
try accel 1 10001 catch e; print(e) end
try accdec 2 -5 catch e; print(e) end
let speed = 100
maxspd 1,2 speed - 100
