# A wait is at most 21474836 tenths (the Robix limit); synchronize takes
# robot time to 7 ms before its end, then a wait of 100 ms does not fit.
synchronize(9223372036854775800)
print(time())
wait 1
print(time())
