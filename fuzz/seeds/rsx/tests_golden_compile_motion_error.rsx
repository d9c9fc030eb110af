# rsx: compile
# Commands are validated on the simulated pod while compiling.
for i = 1 to 20 do
  move 1 by 100
end
