wait 92233720368547758
print(time())
wait 1
print(time())
