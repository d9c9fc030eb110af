func f(n) return f(n + 1) + 1 end
f(0)
