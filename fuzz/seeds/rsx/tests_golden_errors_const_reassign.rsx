# A constant cannot be assigned or declared again.
const HOME = 0
HOME = 5
