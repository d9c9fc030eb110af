# wait takes 0 or more tenths of a second; a negative time is an error.
wait 0
print(time())
let t = 1
wait t - 3
