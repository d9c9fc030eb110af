# SYNTAX TEST "source.rsx" "keywords, any case"
const MAX = 3
# <----- storage.type.rsx
If x > 1 Then print(x) ElseIf x == 0 then y = nil else y = true end
# <-- keyword.control.rsx
#        ^^^^ keyword.control.rsx
#                      ^^^^^^ keyword.control.rsx
#                                    ^^^^ keyword.control.rsx
#                                             ^^^ constant.language.rsx
#                                                 ^^^^ keyword.control.rsx
#                                                          ^^^^ constant.language.rsx
#                                                               ^^^ keyword.control.rsx
for i = 10 to 0 step -5 do break end
# <--- keyword.control.rsx
#          ^^ keyword.control.rsx
#               ^^^^ keyword.control.rsx
#                       ^^ keyword.control.rsx
#                          ^^^^^ keyword.control.rsx
while not done and ok or off do continue end
#     ^^^ keyword.operator.logical.rsx
#              ^^^ keyword.operator.logical.rsx
#                     ^^ keyword.operator.logical.rsx
#                        ^^^ constant.language.rsx
try error("x") catch e print(e) end
# <--- keyword.control.rsx
#              ^^^^^ keyword.control.rsx
for k in keys(m) do return k end
#     ^^ keyword.control.rsx
#                   ^^^^^^ keyword.control.rsx
