# rsx: check
# Words that belong to another statement are reported where they stand;
# the statement they are in still ends at its own `end`.
while false do
  print(1)
else
  print(2)
end
try
  print(3)
end
if true then print(4) catch e print(e) end
print(5) 6
