# rsx: --trace
# Robot time of plain commands (V4 then V13): a coordinated move lasts as
# long as its slowest servo (servo 2: 450 units in 425 ms), digout takes no
# time, wait 10 is one second.
move 1 to -300, 2 to 450, 3 by 100
digout 1 on; wait 10; digout 1 off
print(time(), pos(1), pos(2), pos(3))
