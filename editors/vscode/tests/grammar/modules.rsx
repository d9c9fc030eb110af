# SYNTAX TEST "source.rsx" "imports and members"
import qlearn
# <------ keyword.control.import.rsx
#      ^^^^^^ entity.name.namespace.rsx
import "lib/arm.rsx"
# <------ keyword.control.import.rsx
#      ^^^^^^^^^^^^^ string.quoted.double.rsx
let Q = qlearn.train(R, "F", 0.8, 1000)
#             ^ punctuation.accessor.rsx
#              ^^^^^ entity.name.function.member.rsx
print(Q.goal, m.end)
#       ^^^^ variable.other.member.rsx
#               ^^^ variable.other.member.rsx - keyword
