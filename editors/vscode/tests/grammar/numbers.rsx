# SYNTAX TEST "source.rsx" "numbers"
print(42, 3.25, 1e3, 2.5E-3, x1)
#     ^^ constant.numeric.integer.decimal.rsx
#         ^^^^ constant.numeric.float.rsx
#               ^^^ constant.numeric.float.rsx
#                    ^^^^^^ constant.numeric.float.rsx
#                            ^^ variable.other.rsx - constant.numeric
