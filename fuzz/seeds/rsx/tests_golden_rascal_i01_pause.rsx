# I1: pause was replaced by wait (Rascal error 517).
pause 5
