# rsx: compile
# A macro that uses variables is not plain: its commands are inlined where it runs.
let reach = 100
macro stretch
  move 1 to reach
  reach = reach + 100
end
stretch 3
