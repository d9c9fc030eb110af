# rsx: --target emit
# CRLF line ends work: the CR is whitespace (docs/rascal.md).
move 1 to 0
macro nod; move 2 to 300; end
nod 2
