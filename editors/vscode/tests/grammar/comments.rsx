# SYNTAX TEST "source.rsx" "comments"
# a whole line
# <- comment.line.number-sign.rsx punctuation.definition.comment.rsx
let x = 1  # after a statement
#          ^ comment.line.number-sign.rsx punctuation.definition.comment.rsx
#            ^^^^^^^^^^^^^^^^^ comment.line.number-sign.rsx
#   ^ - comment
print("# not a comment")
#      ^^^^^^^^^^^^^^^ string.quoted.double.rsx - comment
