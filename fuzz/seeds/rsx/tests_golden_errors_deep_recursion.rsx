# Recursion without a base case ends in a clean error (no crash); the
# report counts the repeated call instead of listing it 10000 times.
func down(n)
  return down(n + 1)
end
print(down(0))
