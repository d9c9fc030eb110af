# I21: aux is not a command of the USB pod (Rascal 104).
aux 1 on
