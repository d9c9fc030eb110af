# rsx: check
# Declaring a constant's name again is an error that points at both.
const LIMIT = 10
let limit = 11
