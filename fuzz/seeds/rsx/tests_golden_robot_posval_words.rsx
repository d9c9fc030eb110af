# rsx: --trace
# `to minpos`, `to maxpos`, `to initpos` use the servo's current limits.
minpos 2 -500
maxpos 3 700
initpos 4 250
move 2 to minpos, 3 to maxpos, 4 to initpos
print(pos(2), pos(3), pos(4))
