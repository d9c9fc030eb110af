# Operations on the wrong types are run-time errors with the types named
# (no implicit conversion between strings and numbers).
let cases = [
  func () return 1 + "a" end,
  func () return "a" * 2 end,
  func () return [1] - [1] end,
  func () return "a" < 1 end,
  func () return -"a" end,
  func () return nil + 1 end,
  func () return {a: 1}.a.b end,
  func () return (5)[0] end,
  func () return {[1]: 2} end,
  func () let s = "abc"; s[0] = "x" end
]
for c in cases do
  try c() catch e; print(e) end
end
for x in 5 do print(x) end
