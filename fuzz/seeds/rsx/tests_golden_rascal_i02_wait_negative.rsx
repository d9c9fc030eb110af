# I2: a negative wait is an error (Rascal 101 "Number is invalid.").
wait -2
