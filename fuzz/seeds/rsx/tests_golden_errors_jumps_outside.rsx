# rsx: check
# break and continue belong in loops, return in functions (not in macros).
break
if true then continue end
return 1
macro m
  return
end
func ok()
  for i = 1 to 2 do break end
  return 1
end
