# A hoisted function may run before a global it reads has been declared:
# that is a run-time error, not nil.
func show() return limit end
print(show())
let limit = 5
