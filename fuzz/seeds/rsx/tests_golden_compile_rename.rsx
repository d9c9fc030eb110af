# rsx: compile
# A macro name the Nexus would read as a command (it starts with `move`) is renamed.
macro movearm
  jump 3 to 200
end
macro waiting
  wait 1
end
movearm
waiting 2
