# rsx: compile
# Motion that depends on a sensor cannot be plain Rascal: refused at the read.
move 1 to 100
if sensor(2) > 300 then
  move 1 to 0
end
