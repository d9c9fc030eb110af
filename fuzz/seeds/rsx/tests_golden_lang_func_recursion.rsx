# Functions: recursion, early return, `return` without a value, and the
# default return value nil when the body ends without `return`.
func fact(n)
  if n <= 1 then return 1 end
  return n * fact(n - 1)
end
func fib(n)
  if n < 2 then return n end
  return fib(n - 1) + fib(n - 2)
end
func first_negative(xs)
  for x in xs do
    if x < 0 then return x end
  end
  return "none"
end
func stop_early()
  return
  print("never")
end
func no_return(x)
  let y = x + 1
end
print(fact(20))
print(fib(15))
print(first_negative([3, -2, -5]), first_negative([1]))
print(stop_early(), no_return(1))
