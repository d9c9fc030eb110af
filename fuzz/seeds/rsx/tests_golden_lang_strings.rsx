# Strings: index by character (from 0, negative from the end), len counts
# characters, `+` joins, `has` finds a substring, `for in` walks characters;
# there is no implicit conversion (str, int, float convert).
let s = "héllo"
print(s[0], s[1], s[-1], len(s))
print(s + " world", has(s, "ll"), has(s, "x"))
for c in "ab" do print(c) end
print("n=" + str(3), int("12") + 1, float("2.5") * 2)
print("abc" < "abd", "" == "", type(s[0]))
