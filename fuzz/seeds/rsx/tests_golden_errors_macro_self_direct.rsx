# A macro calling itself is an error found before the program runs
# (Rascal: "Cannot call the same macro in its own definition.").
print("not printed: nothing runs")
macro spin
  move 1 by 10
  spin
end
spin
