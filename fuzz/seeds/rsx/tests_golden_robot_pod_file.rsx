# rsx: --pod pod_small.toml
# A pod file sets the servo count and the configured values `default` restores.
print(prop(1, "maxspd"), prop(2, "minpos"), prop(2, "maxpos"))
maxspd 1 300
maxspd 1 default
print(prop(1, "maxspd"))
move 3 to 0
