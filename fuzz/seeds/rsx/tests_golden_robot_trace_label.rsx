# rsx: --trace --pod pod_small.toml
# The trace shows the pod's name and each command's start time.
move 1 to 100
move 2 to 50
