# Integer literals must fit in 64 bits.
let big = 9223372036854775808
