digout 1 on
wait 10
digout 1 off
