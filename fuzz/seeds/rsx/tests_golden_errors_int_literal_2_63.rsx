# rsx: check
# 9223372036854775808 is an int only as the smallest int, right after a
# minus: subtracting it, or negating it in brackets, is a literal too large.
let ok = -9223372036854775808
let a = 1 - 9223372036854775808
let b = -(9223372036854775808)
let c = [9223372036854775808]
