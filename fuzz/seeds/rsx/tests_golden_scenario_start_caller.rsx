# The Start function's checks, in order (see start.toml).
import msg
synchronize(10)
for args in [["nobody", "mix", 1], ["mixer", "pour", 1], ["mixer", "mix", 9], ["mixer", "mix", 2]] do
  try
    start(args[0], args[1], args[2])
    print("started", args)
  catch e
    print(args, "->", e)
  end
end
print("done:", synchronize("mixer", 5000))
