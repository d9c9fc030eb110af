# SYNTAX TEST "source.rascal" "plain Rascal"
macro if; move 2 by 100; end
# <----- storage.type.function.macro.rsx
#     ^^ entity.name.function.macro.rsx
#         ^^^^ keyword.other.motion.rsx
#                        ^^^ keyword.control.rsx
if 2
wait 10 # tenths of a second
# <---- keyword.other.motion.rsx
#       ^^^^^^^^^^^^^^^^^^^^ comment.line.number-sign.rsx
<podScript name="x">
# <-------------------- meta.tag.xml.rascal
