# if / elseif / else: the first true arm runs; no arm may run; arms nest.
func classify(d)
  if d > 10 then
    return "far"
  elseif d > 0 then
    return "near"
  elseif d == 0 then
    return "here"
  else
    return "behind"
  end
end
print(classify(20), classify(5), classify(0), classify(-3))
if false then
  print("never")
end
if 1 < 2 then
  if 2 < 1 then
    print("no")
  else
    print("nested else")
  end
end
