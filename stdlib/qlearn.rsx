# qlearn — tabular Q-learning, as in the seed paper (section 3).
#
#   import qlearn
#   let R = qlearn.rooms({"A": ["E"], "B": ["D", "F"], ...}, "F")
#   let Q = qlearn.train(R, "F", 0.8, 1000)
#   print(qlearn.path(Q, "C", "F"))        # ["C", "D", "B", "F"]
#   qlearn.save(Q, "rooms.qmap.json")       # the map the robots share
#
# Values
#   R (rewards) is a map {states: [...], r: {...}}: `states` lists the state
#   names in order, and r[s] maps each state that s can move to onto the
#   reward of that move. No entry means no door (the paper's -1):
#     {"states": ["A", "B"], "r": {"A": {"B": 100}, "B": {"A": 0, "B": 100}}}
#   Q (learned values) has the same shape under `q`, plus how it was
#   learned: goal, alpha, episodes, seed, stream, learning_rate, epsilon,
#   step_reward and max_steps (when one was given):
#     {"states": [...], "goal": "F", "q": {"A": {"E": 400.0}, ...}, "alpha": 0.8, ...}
#   Read them like any map: Q.q["A"]["E"], R.states. The actions of a state
#   are always listed in the order of the states. State names are strings
#   and keep their case.
#
# The functions below without a body are native (Rust); their
# documentation is here with the rest.

# qlearn.rooms(doors, goal) -> R
#   R from a door map: for each room, the list of rooms it has a door to,
#   e.g. {"A": ["E"], "B": ["D", "F"], "C": ["D"], "D": ["B", "C", "E"],
#   "E": ["A", "D", "F"], "F": ["B", "E", "F"]}. A door is worth 0, a door
#   into the goal 100, and the goal always gets its self-loop worth 100.
#   Doors go one way: list both directions for a door used both ways. The
#   states are the map's keys, in their order. Use string keys ("A": ...):
#   a bare key like A: is lower case. An unknown room is an error.

# qlearn.matrix(states, rows) -> R
#   R from the paper's matrix: rows[i][j] is the reward of moving from
#   states[i] to states[j], -1 or nil where there is no such move. The
#   matrix must be square, one row and one column per state. (To give a
#   real reward of -1, use rooms() or edit R.r.)

# The paper's matrix form. R may also be the matrix itself, a list of
#   rows with -1 (or nil) where there is no door, its states numbered from
#   0: train(R, 5, 0.8, 1000) then returns Q as a matrix too (nil where
#   there is no door), and normalize, path, best, route, table, save,
#   to_dot and to_svg take it as it is, so the paper's example reads as
#   printed: N = normalize(Q); N[3][1] is 80. (A matrix Q holds only the
#   values: how it was learned is not kept with it.)

# qlearn.train(R, goal, alpha, episodes) -> Q
# qlearn.train(R, goal, {alpha: .., episodes: .., learning_rate: ..,
#                        epsilon: .., max_steps: .., step_reward: ..}) -> Q
#   The paper's algorithm: Q starts at zero; each episode starts in a
#   random state and, until it reaches the goal, picks a random action a
#   of its state s, moves to s' and sets
#       Q(s, a) = R(s, a) + alpha * max Q(s', ·)
#   (max is 0 when s' has no actions). An episode always makes at least
#   one move, so episodes that start at the goal learn the goal's own row;
#   an episode that reaches a state with no way out ends there.
#   alpha is the paper's learning parameter (the discount), 0 <= alpha <= 1.
#   The options form adds the usual extensions (defaults give the paper):
#     learning_rate  step size: Q += learning_rate * (target - Q)   (1)
#     epsilon        chance of a random action, else the best one   (1)
#     max_steps      most moves in one episode                      (none)
#     step_reward    added to the reward of every move, e.g. -1     (0)
#   Without max_steps, training refuses a model where some state with
#   actions cannot reach the goal (it could move forever), and epsilon 0.
#   Random choices come from a ChaCha8 generator seeded with --seed (drawn
#   with rand's random_range and random): the
#   n-th call of train in a program uses stream n, so a program trains the
#   same tables on every run and every platform. On a terminal, a training
#   that runs longer than about a second shows a progress bar on stderr.

# qlearn.path(Q, start, goal) -> list of state names
#   The greedy trajectory from start to the goal, both included: at each
#   state the best action (the first in state order on a tie). An error
#   when the policy leads to a state with no way out, or loops.

# qlearn.best(Q, s) -> state name or nil
#   Where the best action of s leads (first in state order on a tie); nil
#   when s has no actions.

# qlearn.normalize(Q) -> Q
#   A copy of Q whose values are ints: the percent of the largest absolute
#   value, rounded to the nearest integer, halves away from zero (as
#   round() does). All 0 when Q is all 0. The paper's rooms give 100 on
#   the goal's self-loop and the doors into it, and 80, 64, 51 further off.

# qlearn.save(Q, file)
#   Writes Q as JSON (format "rsx-qlearn", version 1: state names, values,
#   goal, alpha, episodes, seed, ...). The write is atomic: a temporary
#   file in the same directory, flushed to disk, then renamed over the
#   file, so a crash never leaves half a map. The path is relative to the
#   current directory.

# qlearn.load(file) -> Q
# qlearn.load(file, R) -> Q
#   Reads a map written by save. A file that is not valid JSON, not such a
#   map, of another version, or inconsistent (unknown states, values that
#   are not numbers) is a clear error. With R, the map must also have
#   exactly R's states and doors.

# qlearn.to_dot(Q) -> string
#   The policy as Graphviz DOT text: states as nodes (the goal doubled),
#   every action an arrow labelled with its normalized value, the best
#   actions of each state bold. `dot -Tpng` draws it.

# qlearn.to_svg(Q) -> string
# qlearn.to_svg(Q, file) -> string
# qlearn.to_svg(Q, file, places) -> string
#   The same drawing as a standalone SVG document: up to 16 states on a
#   circle, more on a square grid in state order, or, with places (a map
#   from every state to its [column, row], e.g. {"r0c0": [0, 0], ...}),
#   each state where it belongs: columns count from left to right and rows
#   from the top down (row 0 is the top row, as a grid is printed). With a file (not nil), also writes it
#   there (atomically, relative to the current directory).

# qlearn.table(M) -> string
#   R or Q as a text table with the state names along both sides, one row
#   per state and one column per state it could move to; "-" where there
#   is no action. Floats are shown to two decimals. A matrix (R as the
#   paper writes it, or Q trained from one) is shown the same way, its
#   states numbered from 0.
func table(m)
  if type(m) == "list" then
    return table(_matrix_map(m))
  end
  if type(m) != "map" or not has(m, "states") then
    error("`qlearn.table` expects R or Q, not " + type(m))
  end
  let rows = nil
  if has(m, "q") then
    rows = m.q
  elseif has(m, "r") then
    rows = m.r
  else
    error("`qlearn.table` expects R or Q (a map with `r` or `q`)")
  end
  let states = m.states
  let width = 1
  let grid = []
  for s in states do
    width = max(width, len(s))
    let line = []
    for t in states do
      let c = "-"
      if has(rows, s) and has(rows[s], t) then
        c = _cell(rows[s][t])
      end
      width = max(width, len(c))
      push(line, c)
    end
    push(grid, line)
  end
  let out = _pad("", width)
  for t in states do
    out = out + "  " + _pad(t, width)
  end
  for i = 0 to len(states) - 1 do
    out = out + "\n" + _pad(states[i], width)
    for c in grid[i] do
      out = out + "  " + _pad(c, width)
    end
  end
  return out
end

# A matrix (R as the paper writes it, or Q learned from one) in the map
# form of R: states numbered from 0, nil or -1 meaning no door.
func _matrix_map(m)
  let states = []
  let rows = {}
  for i = 0 to len(m) - 1 do
    if type(m[i]) != "list" then
      error("`qlearn.table` expects R or Q; row " + str(i) + " of the matrix is " + type(m[i]))
    end
    push(states, str(i))
    let row = {}
    for j = 0 to len(m[i]) - 1 do
      let v = m[i][j]
      if v != nil and v != -1 then row[str(j)] = v end
    end
    rows[str(i)] = row
  end
  return {states: states, r: rows}
end

# qlearn.route(Q, start, goal) -> string
#   The path from start to the goal as text: "C -> D -> B -> F".
func route(q, start, goal)
  return join(path(q, start, goal), " -> ")
end

# One table cell: ints as they are, floats to two decimals.
func _cell(v)
  if type(v) == "float" then
    return str(round(v * 100) / 100)
  end
  return str(v)
end

# `s` right-aligned in `width` characters.
func _pad(s, width)
  while len(s) < width do
    s = " " + s
  end
  return s
end
