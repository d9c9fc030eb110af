# Deep mutual recursion: each call site is shown once with its count.
func ping(n) return pong(n + 1) end
func pong(n) return ping(n + 1) end
ping(0)
