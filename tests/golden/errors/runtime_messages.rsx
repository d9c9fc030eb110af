# Run-time messages name what is wrong: the items two lists differ at, an
# integer that is too large, a float shown as a float.
try print([1] < ["a"]) catch e print(e) end
try print([[1, 2], 3] < [[1, "x"], 3]) catch e print(e) end
try print(int("9223372036854775808")) catch e print(e) end
try print(int("12x")) catch e print(e) end
import qlearn
let R = qlearn.rooms({"A": ["B"], "B": []}, "B")
try qlearn.train(R, "B", 2.0, 5) catch e print(e) end
try qlearn.train(R, "B", float("nan"), 5) catch e print(e) end
