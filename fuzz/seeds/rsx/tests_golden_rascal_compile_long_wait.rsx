# `rsx compile` never writes a wait the Nexus would refuse (Robix error 101).
# rsx: compile
move 1 to 100
wait 99999999999
