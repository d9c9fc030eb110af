# rsx: --target emit
# V15: power as a percentage, off and on.
power all 60; power 2 off; power 2 on
