# I16: power is 0..100 (Rascal 102 "Number is out of range.").
power 1 150
