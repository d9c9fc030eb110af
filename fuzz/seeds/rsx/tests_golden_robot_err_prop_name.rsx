# prop() names one of the Robix properties.
print(prop(1, "speed"))
