# accdec sets accel and decel together; `all` reaches every servo.
accdec all 25
print(prop(1, "accel"), prop(1, "decel"), prop(6, "accel"), prop(6, "decel"))
