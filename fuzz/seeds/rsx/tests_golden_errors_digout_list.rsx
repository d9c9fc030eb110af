# Errors in a digout list speak of digouts; invert and power lists are
# servos.
try digout "1" on catch e; print(e) end
try digout 1.0 on catch e; print(e) end
try digout 3 on catch e; print(e) end
try digout 2, 2 off catch e; print(e) end
try invert "1" on catch e; print(e) end
try power 7 50 catch e; print(e) end
digout 0 on
