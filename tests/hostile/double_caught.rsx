let s = "ab"
try
  while true do s = s + s end
catch e
  print("caught:", e)
end
print(len(s))
