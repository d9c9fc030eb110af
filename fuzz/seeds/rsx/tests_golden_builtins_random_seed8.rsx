# rsx: --seed 8
# Another seed gives other numbers (compare random_seed7.rsx).
let draws = []
for i = 1 to 8 do push(draws, random(1, 100)) end
print(draws)
print(random(0, 1), random(-5, 5), random(1000, 1000000))
