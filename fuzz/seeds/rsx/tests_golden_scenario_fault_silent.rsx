# A robot that never sends what its partner waits for (see fault.toml).
import msg
synchronize(60000)
print("never printed: the halt stops this robot first")
