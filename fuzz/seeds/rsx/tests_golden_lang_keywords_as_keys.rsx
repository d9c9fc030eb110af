# After `.` and as bare map keys, keywords are names (`m.to`, `{end: 1}`),
# except the value words: `{true: 1}` has the bool key true and `{on: 1}`
# the bool key true too.
let m = {end: 1, to: 2, move: 3}
m.all = 4
print(m, m.end + m.to + m.move + m.all)
let b = {true: "yes", false: "no"}
print(b, b[1 == 1], b[false])
print({on: 1, off: 0}[true])
