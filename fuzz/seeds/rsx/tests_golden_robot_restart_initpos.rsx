# rsx: --trace
# restart sends every servo back to its initpos.
initpos 1 300
move 1 to -300, 2 to 400
restart
print(pos(1), pos(2))
