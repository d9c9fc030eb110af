# The language is case-insensitive: keywords, command names, variable,
# function and macro names, bare map keys and field names. Only string
# contents (and so string map keys) keep their case.
LET Speed = 80
speed = SPEED + 1
Print(sPeEd)
FUNC Double(X) RETURN x * 2 END
print(DOUBLE(4))
Macro Wave; Move 1 To 100; END
WAVE
MOVE All To InitPos
print(POS(1))
If TRUE Then print("yes") ElseIf False Then print("no") End
let m = {Key: 1, "Key": 2}
print(m, m.KEY, m["Key"])
