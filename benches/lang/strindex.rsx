# Indexing a 400 000-character ASCII string character by character.
let parts = []
for i = 1 to 40000 do push(parts, "abcdefghij") end
let s = join(parts, "")
let n = 0
for i = 0 to len(s) - 1 do
  if s[i] == "e" then n = n + 1 end
end
print(len(s), n)
