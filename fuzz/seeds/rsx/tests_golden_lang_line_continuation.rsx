# A statement continues on the next line after a binary operator or a
# comma, and anywhere inside (...), [...] and {...}.
let total = 1 +
  2 *
  3
print(total)
let ok = true and
  not false or
  false
print(ok)
let cmp = 3 >=
  2
print(cmp)
let l = [
  1,
  2,
  3
]
let m = {
  a: 1,
  "b": 2
}
print(l, m)
print(
  "one",
  "two"
)
let x = (10
  - 4)
print(x)
move 1 to 100,
  2 to 200
print(pos(1), pos(2))
