movearm
# Robix 1.1.0, observed: its Usbor got `movearm`, no error.
