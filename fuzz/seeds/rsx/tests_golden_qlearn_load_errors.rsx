# qlearn.load refuses anything that is not a consistent Q map, with a
# clear error (and never a crash).
import qlearn

func try_load(name)
  try
    qlearn.load("data/" + name)
    print(name, "loaded")
  catch e
    print(name + ":", e)
  end
end

try_load("missing.qmap.json")
try_load("truncated.qmap.json")
try_load("not_json.qmap.json")
try_load("array.qmap.json")
try_load("other_format.qmap.json")
try_load("future_version.qmap.json")
try_load("no_states.qmap.json")
try_load("unknown_state.qmap.json")
try_load("not_a_number.qmap.json")
try_load("bad_goal.qmap.json")
try_load("bad_episodes.qmap.json")
try_load("dup_state.qmap.json")
for bad in ["", 42, "data"] do
  try
    qlearn.load(bad)
  catch e
    print(e)
  end
end

# A good map that does not fit other rooms.
let R = qlearn.rooms({"A": ["B"], "B": ["A"]}, "B")
let map = "data/two_rooms.qmap.json"
print(qlearn.load(map, R).q)
let R2 = qlearn.rooms({"A": [], "B": ["A"]}, "B")
try
  qlearn.load(map, R2)
catch e
  print(e)
end
let R3 = qlearn.rooms({"A": ["C"], "C": ["A"]}, "C")
try
  qlearn.load(map, R3)
catch e
  print(e)
end
