# arm.rsx — A1 of the seed paper: the stationary arm that spoons the
# concrete mix into the mixer, in the ratio cement : sand : gravel : water.
#
#   rsx run examples/arm.rsx                    # the paper's 1 : 2 : 3 : 9
#   rsx run examples/arm.rsx -- 2 4 6 18        # any other ratio
#   rsx compile examples/arm.rsx -o arm.rbx     # the same motion as plain Rascal
#
# Servo 1 turns the base, 2 and 3 are shoulder and elbow, 4 tilts the spoon.

# Base angle of each bin, and of the mixer.
const BINS = {cement: -900, sand: -450, gravel: 0, water: 450}
const MIXER = 900
const MATERIALS = ["cement", "sand", "gravel", "water"]

let ratio = [1, 2, 3, 9]
let given = args()
if len(given) == 4 then
  ratio = []
  for x in given do
    let n = int(x)
    assert(n >= 0, "a ratio part cannot be negative")
    push(ratio, n)
  end
elseif len(given) != 0 then
  error("give four numbers: cement sand gravel water (e.g. -- 1 2 3 9)")
end

maxspd all 120
accdec all 30
move all to initpos

# Lower the spoon into the bin below it and fill it.
macro dip
  move 2 to -600, 3 to 500
  move 4 to -300
  move 2 to 0, 3 to 0
end

# Empty the spoon into the mixer.
macro tip
  move 4 to 600
  wait 3
  move 4 to 0
end

func spoon(material, n)
  for i = 1 to n do
    move 1 to BINS[material]
    dip
    move 1 to MIXER
    tip
  end
  print(material + ":", n, "spoons")
end

let total = 0
for i = 0 to len(MATERIALS) - 1 do
  spoon(MATERIALS[i], ratio[i])
  total = total + ratio[i]
end
move all to initpos
print("mix poured:", join(ratio, " : "), "=", total, "spoons")
