# Every qlearn function reports bad arguments as a catchable run-time
# error that names the function and the problem.
import qlearn

func check(what, f)
  try
    f()
    print(what + ": no error")
  catch e
    print(what + ": " + e)
  end
end

let doors = {"A": ["E"], "B": ["D", "F"], "C": ["D"], "D": ["B", "C", "E"], "E": ["A", "D", "F"], "F": ["B", "E", "F"]}
let R = qlearn.rooms(doors, "F")
let Q = qlearn.train(R, "F", 0.8, 300)

# rooms
check("doors not a map", func() qlearn.rooms(["A"], "A") end)
check("doors not a list", func() qlearn.rooms({"A": "B"}, "A") end)
check("door not a name", func() qlearn.rooms({"A": [1]}, "A") end)
check("unknown room", func() qlearn.rooms({"A": ["B"]}, "A") end)
check("unknown goal", func() qlearn.rooms({"A": ["A"]}, "Z") end)
check("bare keys", func() qlearn.rooms({A: ["B"], B: ["A"]}, "B") end)
check("goal not a string", func() qlearn.rooms({"A": ["A"]}, 1) end)
check("no rooms", func() qlearn.rooms({}, "A") end)

# matrix: wrong shapes
check("too few rows", func() qlearn.matrix(["A", "B"], [[0, 0]]) end)
check("short row", func() qlearn.matrix(["A", "B"], [[0, 0], [0]]) end)
check("not a number", func() qlearn.matrix(["A"], [["x"]]) end)
check("rows not lists", func() qlearn.matrix(["A"], [1]) end)
check("state twice", func() qlearn.matrix(["A", "A"], [[0, 0], [0, 0]]) end)
check("state not a string", func() qlearn.matrix([1], [[0]]) end)

# train
check("R not a map", func() qlearn.train(5, "F", 0.8, 10) end)
check("R without r", func() qlearn.train({states: ["A"]}, "A", 0.8, 10) end)
check("R with unknown state", func() qlearn.train({states: ["A"], r: {"A": {"B": 0}}}, "A", 0.8, 10) end)
check("unknown goal", func() qlearn.train(R, "G", 0.8, 10) end)
check("alpha too big", func() qlearn.train(R, "F", 1.5, 10) end)
check("alpha not a number", func() qlearn.train(R, "F", "0.8", 10) end)
check("negative episodes", func() qlearn.train(R, "F", 0.8, -1) end)
check("float episodes", func() qlearn.train(R, "F", 0.8, 10.5) end)
check("three arguments", func() qlearn.train(R, "F", 0.8) end)
check("unknown option", func() qlearn.train(R, "F", {alpha: 0.8, episodes: 5, epsilon_: 1}) end)
check("option missing", func() qlearn.train(R, "F", {alpha: 0.8}) end)
check("epsilon 0", func() qlearn.train(R, "F", {alpha: 0.8, episodes: 5, epsilon: 0}) end)
check("learning_rate 0", func() qlearn.train(R, "F", {alpha: 0.8, episodes: 5, learning_rate: 0}) end)
check("max_steps 0", func() qlearn.train(R, "F", {alpha: 0.8, episodes: 5, max_steps: 0}) end)
check("trap", func() qlearn.train(qlearn.rooms({"A": ["A"], "G": []}, "G"), "G", 0.8, 5) end)

# path, best
check("unknown start", func() qlearn.path(Q, "Z", "F") end)
check("unknown goal", func() qlearn.path(Q, "C", "f") end)
check("not a Q", func() qlearn.path(R, "C", "F") end)
let untrained = qlearn.train(R, "F", 0.8, 0)
check("untrained loops", func() qlearn.path(untrained, "C", "F") end)
let stuck = {states: ["a", "b", "c"], q: {"a": {"b": 1}, "b": {}, "c": {}}}
check("dead end", func() qlearn.path(stuck, "a", "c") end)
check("no way out", func() qlearn.path(stuck, "b", "c") end)
check("best unknown", func() qlearn.best(Q, "Z") end)
check("best of a number", func() qlearn.best(Q, 3) end)
check("Q value not a number", func() qlearn.best({states: ["a"], q: {"a": {"a": "x"}}}, "a") end)

# save, to_svg
check("file not a string", func() qlearn.save(Q, 3) end)
check("no such directory", func() qlearn.save(Q, "no/such/dir/q.json") end)
check("onto a directory", func() qlearn.save(Q, "data") end)
check("svg no such directory", func() qlearn.to_svg(Q, "no/such/dir/q.svg") end)
check("places missing", func() qlearn.to_svg(Q, nil, {"A": [0, 0]}) end)
check("place not a pair", func() qlearn.to_svg(Q, nil, {"A": [0]}) end)
check("place unknown", func() qlearn.to_svg(Q, nil, {"Z": [0, 0]}) end)
check("places not a map", func() qlearn.to_svg(Q, nil, [1]) end)
check("normalize a list", func() qlearn.normalize([1]) end)
