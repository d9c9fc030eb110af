# Moves for two seconds of robot time (see report_every.toml).
import msg
winsock()
maxspd 1 25
move 1 to 1000
move 1 to 0
