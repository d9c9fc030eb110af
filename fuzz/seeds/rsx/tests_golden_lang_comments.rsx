# `#` starts a comment to the end of the line, on its own line or after a
# statement; a `#` inside a string is text; a comment may follow an
# operator that continues the line.
print("a") # trailing comment ; print("not run")
    # indented comment
let x = 1 + # the statement continues on the next line
  2
print(x, "# not a comment")
#print("commented out")
