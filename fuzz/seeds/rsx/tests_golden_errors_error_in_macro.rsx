# A run-time error inside a macro shows where the macro was called; the
# commands before the error have run (the trace shows them).
# rsx: --trace
macro reach
  move 1 to 500
  move 2 to pos(1) * 4
end
reach
