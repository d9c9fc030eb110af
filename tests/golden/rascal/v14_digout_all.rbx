digout all off
