# p0pos is an absolute output value 800..5400.
p0pos 1 700
