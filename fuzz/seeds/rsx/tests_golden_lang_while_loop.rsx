# while repeats while its condition is true; a false condition skips the body.
let i = 0
let total = 0
while i < 5 do
  i = i + 1
  total = total + i
end
print(i, total)
while false do
  print("never")
end
let items = [3, 2, 1]
while items do
  print(pop(items))
end
