# rsx: --target emit
# digouts switch on and off; `all` covers both of the Classic pod's.
digout 1 on
digout all off
digout 2 on
