# Every escape of the language reference (docs/language.md, "Text"):
# `\n`, `\t`, `\r`, `\0`, `\"` and `\\`, each one character, all six
# different, each shown with its own escape when quoted in a list, and
# each the character it names (split and join see it as that character).
let escs = ["\n", "\t", "\r", "\0", "\"", "\\"]
print(escs)
for e in escs do print(len(e)) end
let seen = {}
for e in escs do seen[e] = true end
print(len(seen))
print(split("a\rb\nc", "\n"), split("a\rb\nc", "\r"))
print(["x\ty", "\"q\"", "back\\slash", "nul\0end"])
print(len("\r\n"), "\r\n" == "\n\n", "\r" == "\n", "\0" == "")
