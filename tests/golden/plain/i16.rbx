power 1 150
# Robix 1.1.0, observed: its Usbor got `power 1 150`, no error.
