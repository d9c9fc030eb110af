# A block may sit on one line: a statement may follow `then`, `do` and
# `else` directly, and no separator is needed before `end`, `else`, `elseif`.
let d = -1
if d < 0 then move 1 to 0 end
if d > 0 then print("pos") elseif d == 0 then print("zero") else print("neg") end
let i = 0
while i < 3 do i = i + 1 end
for j = 1 to 2 do print(j) end
for c in "ab" do print(c) end
func sq(x) return x * x end
macro hop; print("hop"); end
hop
print(sq(i))
try error("x") catch e; print("caught", e) end
try error("y") catch print("caught again") end
