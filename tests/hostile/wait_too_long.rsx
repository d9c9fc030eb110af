wait 92233720368547759
print(time())
