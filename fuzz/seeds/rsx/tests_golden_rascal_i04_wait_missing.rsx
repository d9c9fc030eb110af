# I4: wait needs a value (Rascal 101).
wait
