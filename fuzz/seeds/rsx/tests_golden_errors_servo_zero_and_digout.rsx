# Servo 0, negative servos (a servo item is a primary expression, so a
# negative one is written in parentheses), digouts beyond the pod, and
# servo numbers that are not ints are run-time errors.
try move 0 to 0 catch e; print(e) end
try power (-1) on catch e; print(e) end
try digout 3 on catch e; print(e) end
try invert 1.5 on catch e; print(e) end
try move "1" to 0 catch e; print(e) end
digout 1,2,3 on
