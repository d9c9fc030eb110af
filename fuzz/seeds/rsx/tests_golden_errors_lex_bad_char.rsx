# Characters that are not part of any token are lex errors, one diagnostic
# each (the parser does not report them a second time), all in one run.
let x = 1 @ 2
print($)
let y = 'single quotes'
