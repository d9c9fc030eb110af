# len: characters of a string, items of a list, entries of a map.
print(len(""), len("héllo"), len([1, [2, 3]]), len({a: 1, b: 2}), len([]))
for v in [5, 2.5, nil, true, print] do
  try len(v) catch e; print(e) end
end
len(3)
