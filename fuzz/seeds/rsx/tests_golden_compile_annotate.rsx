# rsx: compile --annotate
# --annotate puts a `# file:line` comment before each line.
macro tap
  digout 1 on
  digout 1 off
end
move 1 to 10
tap 2
