# rsx: --seed 7
# Same seed, same numbers: this file draws exactly what random_seed7.rsx
# draws and its expected output is the same.
let draws = []
for i = 1 to 8 do push(draws, random(1, 100)) end
print(draws)
print(random(0, 1), random(-5, 5), random(1000, 1000000))
