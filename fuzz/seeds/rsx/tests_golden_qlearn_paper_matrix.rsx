# The paper's R typed in as printed: a plain matrix, rooms numbered from 0,
# -1 where there is no door, the outside (room 5) the goal. Q and its
# normalized form index like the matrix.
import qlearn
let R = [[-1, -1, -1, -1, 0, -1],
         [-1, -1, -1, 0, -1, 100],
         [-1, -1, -1, 0, -1, -1],
         [-1, 0, 0, -1, 0, -1],
         [0, -1, -1, 0, -1, 100],
         [-1, 0, -1, -1, 0, 100]]
let Q = qlearn.train(R, 5, 0.8, 1000)
let N = qlearn.normalize(Q)
print(N[3][1], N[4][5], N[2][3], Q[1][5], N[0][0])
print(qlearn.table(N))
print(qlearn.route(Q, 2, 5), qlearn.path(N, 2, 5), qlearn.best(Q, 4))
print(qlearn.table(R))
