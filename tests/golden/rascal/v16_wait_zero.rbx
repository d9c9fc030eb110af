move 1 to 500
wait 0
digout 2 on
