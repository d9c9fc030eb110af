MOVE All To InitPos
# Robix 1.1.0, observed: its Usbor got `MOVE All To InitPos`, no error.
