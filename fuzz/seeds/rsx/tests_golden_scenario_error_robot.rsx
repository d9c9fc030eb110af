# A run-time error in one robot ends that robot only.
import msg
msg.broadcast("hello", nil)
print(1 // 0)
