# The benchmark grid world: 50 x 50 cells with broken walls, the goal in
# the bottom-right corner, trained with the paper's algorithm (random
# moves) for 20 000 episodes of at most 2 500 moves. `cargo bench --bench
# qlearn` times the same training natively and against pure Python; this
# is the same world built and trained from rsx:
#
#   cargo run --release -- run benches/grid.rsx
import qlearn

const SIZE = 50

# The same walls as benches/qlearn_grid.py.
func wall(r, c)
  return (c % 10 == 5 and r % 10 != 2) or (r % 10 == 7 and c % 10 != 2 and c % 10 != 8)
end

func cell(r, c)
  return "r" + str(r) + "c" + str(c)
end

let doors = {}
for r = 0 to SIZE - 1 do
  for c = 0 to SIZE - 1 do
    if not wall(r, c) then
      let next = []
      for m in [[r - 1, c], [r + 1, c], [r, c - 1], [r, c + 1]] do
        let nr = m[0]
        let nc = m[1]
        if nr >= 0 and nr < SIZE and nc >= 0 and nc < SIZE and not wall(nr, nc) then
          push(next, cell(nr, nc))
        end
      end
      doors[cell(r, c)] = next
    end
  end
end
let goal = cell(SIZE - 1, SIZE - 1)
let R = qlearn.rooms(doors, goal)
let Q = qlearn.train(R, goal, {alpha: 0.8, episodes: 20000, max_steps: 2500})
let route = qlearn.path(Q, "r0c0", goal)
print(len(R.states), "free cells;", Q.episodes, "episodes")
print("moves from r0c0 to the goal:", len(route) - 1)
let top = 0.0
for s in keys(Q.q) do
  for t in keys(Q.q[s]) do top = max(top, Q.q[s][t]) end
end
print("largest Q:", top)
