move 1 to 100
  wait	
# Robix 1.1.0, observed: its Usbor got `move 1 to 100`, then error 101 token "" line 1 column 0 characters 16..20.
