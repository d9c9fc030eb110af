# A servo number outside the pod is an error at that number.
move 1, 7 to 0
