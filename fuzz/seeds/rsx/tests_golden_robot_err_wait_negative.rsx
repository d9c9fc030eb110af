# wait needs 0 or more tenths (Rascal I2).
wait -2
