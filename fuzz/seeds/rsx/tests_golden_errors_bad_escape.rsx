# rsx: check
# A bad escape underlines the escape, not the whole string.
print("tab\there and a \q here")
let path = "C:\data"
