# SYNTAX TEST "source.rsx" "functions, macros and calls"
func area(w, h)
# <---- storage.type.function.rsx
#    ^^^^ entity.name.function.rsx
#        ^ punctuation.section.parameters.begin.rsx
#         ^ variable.parameter.rsx
#          ^ punctuation.separator.parameters.rsx
#            ^ variable.parameter.rsx
#             ^ punctuation.section.parameters.end.rsx
  return w * h
end
let tick = func (n) return n + 1 end
#          ^^^^ storage.type.function.rsx
#                ^ variable.parameter.rsx
macro Wave
# <----- storage.type.function.macro.rsx
#     ^^^^ entity.name.function.macro.rsx
  move 1 to 100
end
Wave 3
print(area(2, 3), len("x"))
# <----- support.function.builtin.rsx
#     ^^^^ entity.name.function.call.rsx
#                 ^^^ support.function.builtin.rsx
let print = 1
#   ^^^^^ variable.other.rsx - support.function
