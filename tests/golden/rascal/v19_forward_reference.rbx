move 1 to 200
wait 3
move 1 to 0
move 1 to 200
wait 3
move 1 to 0
