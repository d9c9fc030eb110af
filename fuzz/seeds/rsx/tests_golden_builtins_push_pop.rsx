# push appends to a list in place (returns nil); pop removes and returns
# the last item. Errors: non-lists, pop from an empty list.
let l = []
push(l, 1)
push(l, [2])
print(l, push(l, "x"))
print(pop(l), pop(l), l)
let alias = l
push(alias, 9)
print(l)
try push("s", 1) catch e; print(e) end
try pop({}) catch e; print(e) end
pop(l); pop(l)
pop(l)
