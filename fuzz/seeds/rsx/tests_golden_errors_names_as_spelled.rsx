# rsx: check
# Names are case-insensitive, but messages quote a name the way it is
# written at the place the message points to.
const HOME = 0
HOME = 1
const Home = 2
print(Speed)
let Total = Undeclared_Fn(1)
Func Travel() end
func TRAVEL() end
macro Nod; Nod; end
macro Wave; end
let WAVE = 1
Waves
print(LEN(1, 2))
Fact 3
func fact(N, n) return 1 end
import World
import QLearning
print(World.Distance)
print(WORLD)
World
print(Nod)
Nod(1, 2)
Cnt = 3
Fact = 2
