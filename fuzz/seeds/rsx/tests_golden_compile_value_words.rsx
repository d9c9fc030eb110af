# rsx: compile
# Plain Rascal commands keep their value words.
move all to initpos
move 1 to maxpos, 2 to minpos
maxpos 4 default
initpos all default
power all on
invert 2 off
digout all off
