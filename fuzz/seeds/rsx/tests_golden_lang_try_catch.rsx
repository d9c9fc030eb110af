# try ... catch e ... end catches run-time errors; `e` is the message.
# Without a name the handler just runs; a body that succeeds skips it;
# errors raised in called functions are caught too; a handler can rethrow.
try
  let z = 1 / 0
  print("never")
catch e
  print("caught:", e)
end
try
  print([1, 2][5])
catch
  print("caught without a name")
end
try
  print("fine")
catch e
  print("never")
end
func risky(x)
  if x > 2 then error("too big: " + str(x)) end
  return x
end
try
  print(risky(1))
  print(risky(3))
catch e
  print(e)
end
try
  try
    error("inner")
  catch e
    error("outer after " + e)
  end
catch e2
  print(e2)
end
let m = {}
try m.missing catch e; print(type(e)) end
