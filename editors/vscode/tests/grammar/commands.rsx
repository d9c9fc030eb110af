# SYNTAX TEST "source.rsx" "Rascal commands and property words"
move 1,2 to 500, 3 by -step
# <---- keyword.other.motion.rsx
#        ^^ keyword.control.rsx
#                  ^^ keyword.other.rsx
#                      ^^^^ variable.other.rsx - keyword
JUMP all TO maxpos
# <---- keyword.other.motion.rsx
#    ^^^ constant.language.rascal.rsx
#           ^^^^^^ keyword.other.property.rsx
maxspd all 80: accel 1 10; decel 2 default
# <------ keyword.other.property.rsx
#            ^ punctuation.terminator.statement.rsx
#              ^^^^^ keyword.other.property.rsx
#                        ^ punctuation.terminator.statement.rsx
#                          ^^^^^ keyword.other.property.rsx
#                                  ^^^^^^^ constant.language.rascal.rsx
invert 3 on; power 1 50; digout 1 off; accdec 1 5
# <------ keyword.other.property.rsx
#        ^^ constant.language.rsx
#            ^^^^^ keyword.other.property.rsx
#                        ^^^^^^ keyword.other.property.rsx
#                                      ^^^^^^ keyword.other.property.rsx
minpos 4 -1000: maxpos 4 1000: initpos 1 0: p0pos 1 3000
# <------ keyword.other.property.rsx
#               ^^^^^^ keyword.other.property.rsx
#                              ^^^^^^^ keyword.other.property.rsx
#                                           ^^^^^ keyword.other.property.rsx
wait 10: restart
# <---- keyword.other.motion.rsx
#        ^^^^^^^ keyword.other.motion.rsx
