# SYNTAX TEST "source.rsx" "operators and brackets"
x = a + b - c * d / e // f % g
# ^ keyword.operator.assignment.rsx
#     ^ keyword.operator.arithmetic.rsx
#         ^ keyword.operator.arithmetic.rsx
#             ^ keyword.operator.arithmetic.rsx
#                 ^ keyword.operator.arithmetic.rsx
#                     ^^ keyword.operator.arithmetic.rsx
#                          ^ keyword.operator.arithmetic.rsx
ok = a == b or a != b and a <= b or a >= b or a < b or a > b
#      ^^ keyword.operator.comparison.rsx
#                ^^ keyword.operator.comparison.rsx
#                           ^^ keyword.operator.comparison.rsx
#                                     ^^ keyword.operator.comparison.rsx
#                                               ^ keyword.operator.comparison.rsx
#                                                        ^ keyword.operator.comparison.rsx
let m = {speed: [1, 2], "k": (3)}
#       ^ punctuation.section.bracket.begin.rsx
#             ^ punctuation.terminator.statement.rsx
#               ^ punctuation.section.bracket.begin.rsx
#                 ^ punctuation.separator.comma.rsx
#                    ^ punctuation.section.bracket.end.rsx
#                               ^ punctuation.section.bracket.end.rsx
#                              ^ punctuation.section.bracket.end.rsx
