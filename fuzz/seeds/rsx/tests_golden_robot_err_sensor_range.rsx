# The Classic pod has 8 sensors.
print(sensor(9))
