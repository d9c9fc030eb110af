# error(msg) raises a run-time error with the message: catchable with try,
# and when uncaught it stops the program with exit code 1.
try error("first") catch e; print("caught", e) end
try error(42) catch e; print("caught", e, type(e)) end
func check(x)
  if x < 0 then error("negative: " + str(x)) end
  return x
end
print(check(1))
check(-2)
print("not reached")
