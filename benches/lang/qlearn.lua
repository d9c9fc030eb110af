local R = {{-1, -1, -1, -1, 0, -1}, {-1, -1, -1, 0, -1, 100}, {-1, -1, -1, 0, -1, -1},
           {-1, 0, 0, -1, 0, -1}, {0, -1, -1, 0, -1, 100}, {-1, 0, -1, -1, 0, 100}}
local goal = 5
local Q = {}
for i = 1, 6 do Q[i] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0} end
local seed = 42
local function rand(n)
  seed = (seed * 1103515245 + 12345) % 2147483648
  return seed % n
end
for episode = 1, 100000 do
  local s = rand(6)
  while s ~= goal do
    local moves = {}
    for a = 0, 5 do
      if R[s + 1][a + 1] >= 0 then moves[#moves + 1] = a end
    end
    local a = moves[rand(#moves) + 1]
    local best = 0.0
    for b = 1, 6 do
      if Q[a + 1][b] > best then best = Q[a + 1][b] end
    end
    Q[s + 1][a + 1] = R[s + 1][a + 1] + 0.8 * best
    s = a
  end
end
local total = 0.0
for i = 1, 6 do
  for j = 1, 6 do total = total + Q[i][j] end
end
print(math.floor(total * 1000))
