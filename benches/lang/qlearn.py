R = [[-1, -1, -1, -1, 0, -1], [-1, -1, -1, 0, -1, 100], [-1, -1, -1, 0, -1, -1],
     [-1, 0, 0, -1, 0, -1], [0, -1, -1, 0, -1, 100], [-1, 0, -1, -1, 0, 100]]
goal = 5
Q = [[0.0] * 6 for _ in range(6)]
seed = 42
def rand(n):
    global seed
    seed = (seed * 1103515245 + 12345) % 2147483648
    return seed % n
for episode in range(100000):
    s = rand(6)
    while s != goal:
        moves = []
        for a in range(6):
            if R[s][a] >= 0:
                moves.append(a)
        a = moves[rand(len(moves))]
        best = 0.0
        for b in range(6):
            if Q[a][b] > best:
                best = Q[a][b]
        Q[s][a] = R[s][a] + 0.8 * best
        s = a
total = 0.0
for i in range(6):
    for j in range(6):
        total = total + Q[i][j]
print(int(total * 1000))
