# for x in ...: list items, map keys (in insertion order), string
# characters. The loop walks a snapshot, so the body may change the list.
for room in ["hall", "lab", 3] do print(room) end
for k in {b: 1, a: 2, "C": 3} do print(k) end
for c in "rsx" do print(c) end
for x in [] do print("never") end
let l = [1, 2]
for x in l do push(l, x * 10) end
print(l)
