# SYNTAX TEST "source.rsx" "strings and escapes"
let s = "a\n\t\r\0\"\\b"
#       ^ string.quoted.double.rsx punctuation.definition.string.begin.rsx
#         ^^ string.quoted.double.rsx constant.character.escape.rsx
#           ^^ constant.character.escape.rsx
#             ^^ constant.character.escape.rsx
#               ^^ constant.character.escape.rsx
#                 ^^ constant.character.escape.rsx
#                   ^^ constant.character.escape.rsx
#                     ^ string.quoted.double.rsx - constant.character.escape.rsx
#                      ^ punctuation.definition.string.end.rsx
let bad = "a\qb"
#           ^^ string.quoted.double.rsx invalid.illegal.escape.rsx
let open = "runs to the end of the line
#          ^^^^^^^^^^^^^^^^^^^^^^^^^^^^ string.quoted.double.rsx
let after = 1
# <--- storage.type.rsx
#           ^ constant.numeric.integer.decimal.rsx
let quoted = 'single'
#            ^^^^^^^^ invalid.illegal.string.rsx
