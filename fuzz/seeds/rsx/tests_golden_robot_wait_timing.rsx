# rsx: --trace
# wait n lets motion finish, then waits n tenths of a second; wait 0 only
# lets motion finish.
move 1 to 500
wait 10
print(time())
wait 0
print(time())
