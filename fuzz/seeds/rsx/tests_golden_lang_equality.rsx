# == compares structurally (lists and maps by contents), ints and floats
# by value; values of different types are unequal. < <= > >= order
# numbers, strings and lists (lexicographically).
print(1 == 1.0, 2 != 2.5, "a" == "a", "a" == "A", 3 == "3", nil == false)
print([1, [2]] == [1, [2]], [1] == [1, 2], {a: 1, b: 2} == {b: 2, a: 1})
print(1 < 2.5, "abc" < "abd", "B" < "a", [1, 2] < [1, 3], [1] < [1, 0])
print(2 <= 2, 3 >= 4, -1 > -2)
let l = [1]
let same = l
push(same, 2)
print(l == same, l)
