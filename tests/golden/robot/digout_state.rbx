digout 1 on
digout all off
digout 2 on
