# rsx: --seed 7
# random(a, b): ints in a..b inclusive from the generator seeded by --seed;
# random_seed7_again.rsx runs the same draws with the same seed and pins
# the same numbers.
let draws = []
for i = 1 to 8 do push(draws, random(1, 100)) end
print(draws)
print(random(0, 1), random(-5, 5), random(1000, 1000000))
