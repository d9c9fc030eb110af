# qlearn.train's options form: learning rate, epsilon-greedy, a cap on
# the moves of an episode, and a reward for every move.
import qlearn

let doors = {"A": ["E"], "B": ["D", "F"], "C": ["D"], "D": ["B", "C", "E"], "E": ["A", "D", "F"], "F": ["B", "E", "F"]}
let R = qlearn.rooms(doors, "F")

# The defaults are the paper's algorithm: same table as the short form.
let P = qlearn.train(R, "F", {alpha: 0.8, episodes: 300})
print(P.learning_rate, P.epsilon, P.step_reward, has(P, "max_steps"))

let Q = qlearn.train(R, "F", {alpha: 0.9, episodes: 2000, learning_rate: 0.5, epsilon: 0.2, max_steps: 25, step_reward: -1})
print(Q.alpha, Q.episodes, Q.learning_rate, Q.epsilon, Q.max_steps, Q.step_reward)
print(qlearn.table(qlearn.normalize(Q)))
for room in R.states do
  print(room, qlearn.route(Q, room, "F"))
end

# max_steps lets training run on rooms from which the goal is out of reach.
let T = qlearn.rooms({"pit": ["pit"], "A": ["B", "pit"], "B": ["A"]}, "B")
let QT = qlearn.train(T, "B", {alpha: 0.5, episodes: 50, max_steps: 10})
print(QT.q)
print(qlearn.route(QT, "A", "B"))
