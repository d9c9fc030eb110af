# Power is a percentage 0..100 (or on/off); 150 is out of range.
power 1 50
print(prop(1, "power"))
let p = 150
power all p
