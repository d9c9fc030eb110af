# Sieve of Eratosthenes over a list of 4 M entries.
let n = 4000000
let flags = []
for i = 0 to n do push(flags, true) end
let count = 0
for i = 2 to n do
  if flags[i] then
    count = count + 1
    let j = i * i
    while j <= n do
      flags[j] = false
      j = j + i
    end
  end
end
print(count)
