# Tabular Q-learning written in rsx: the paper's six rooms, 100 000
# episodes of random exploration (a linear congruential generator, so that
# every language explores the same way), gamma 0.8.
let R = [[-1, -1, -1, -1, 0, -1], [-1, -1, -1, 0, -1, 100], [-1, -1, -1, 0, -1, -1],
         [-1, 0, 0, -1, 0, -1], [0, -1, -1, 0, -1, 100], [-1, 0, -1, -1, 0, 100]]
let goal = 5
let Q = []
for i = 0 to 5 do push(Q, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]) end
let seed = 42
func rand(n)
  seed = (seed * 1103515245 + 12345) % 2147483648
  return seed % n
end
for episode = 1 to 100000 do
  let s = rand(6)
  while s != goal do
    let moves = []
    for a = 0 to 5 do
      if R[s][a] >= 0 then push(moves, a) end
    end
    let a = moves[rand(len(moves))]
    let best = 0.0
    for b = 0 to 5 do
      if Q[a][b] > best then best = Q[a][b] end
    end
    Q[s][a] = R[s][a] + 0.8 * best
    s = a
  end
end
let total = 0.0
for i = 0 to 5 do
  for j = 0 to 5 do total = total + Q[i][j] end
end
print(int(total * 1000))
