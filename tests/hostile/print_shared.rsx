# a list shared 40 levels deep prints as 2^40 items
let l = [1]
for i = 1 to 40 do l = [l, l] end
print(len(str(l)))
