macro try
move 1 by 10
end
try 2
# Robix 1.1.0, observed: its Usbor got `move 1 by 10`; `move 1 by 10`, no error.
