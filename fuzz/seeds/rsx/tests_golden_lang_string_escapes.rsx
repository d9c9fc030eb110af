# String escapes \n \t \" \\ (and \r \0); at the top level print writes
# the raw text, inside lists and maps strings are quoted and escaped.
print("line1\nline2")
print("a\tb")
print("say \"hi\"")
print("back\\slash")
print(len("\n\t\"\\"))
print(["q\"", "b\\", "n\n", "t\t"])
print({"k\"ey": "v"})
