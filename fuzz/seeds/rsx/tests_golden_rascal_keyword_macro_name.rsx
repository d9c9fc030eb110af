# Plain Rascal may call a macro `if`; in rsx `if` is a keyword, and the
# error points at the plain-Rascal mode.
macro if
  move 1 by 10
end
