print("ok")
ÿþ€ invalid
