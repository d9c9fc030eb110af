# A motion value too large for any int is out of range (it is a finite
# number): the command's value is underlined.
for v in [1e300, -1e300, float("inf"), float("nan")] do
  try move 1 to v catch e print(e) end
end
try wait 1e300 catch e print(e) end
accel 1 1e30
