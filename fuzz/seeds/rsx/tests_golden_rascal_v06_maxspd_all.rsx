# rsx: --target emit
# V6: set the top speed of every servo.
maxspd all 50
