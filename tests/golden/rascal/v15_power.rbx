power all 60
power 2 off
power 2 on
