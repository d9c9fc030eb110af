# A1 — pours the concrete mix (1 cement : 2 sand : 3 gravel : 9 water
# spoonfuls) into the container, then uses the Start function to have A2
# mix it and A3 carry it to the target, once per batch; after the last
# batch it sends the stop command.
#   args: the number of batches (default 2)
import msg
import world

const RATIO = [1, 2, 3, 9]
const BINS = [-900, -450, 0, 450]
const MIXER = 900
const MIX_TIME = 4000

let batches = 2
if len(args()) > 0 then batches = int(args()[0]) end

maxspd all 300
accdec all 60

macro dip
  move 2 to -600, 3 to 500
  move 4 to -300
  move 2 to 0, 3 to 0
end
macro tip
  move 4 to 600
  move 4 to 0
end

# The calculated time for a carry: out to the target and back at the
# walker's speed, with room for turns and detours round the white spots.
let carry_limit = 2 * world.travel_time("origin", "target") * 4

winsock()
for batch = 1 to batches do
  msg.task_start("batch " + str(batch), "pour")
  for i = 0 to 3 do
    for n = 1 to RATIO[i] do
      move 1 to BINS[i]
      dip
      move 1 to MIXER
      tip
    end
  end
  msg.task_complete("batch " + str(batch), "pour")
  print("batch", batch, "poured")
  start("A2", "mix", MIX_TIME)
  synchronize("A2", MIX_TIME + 2000)
  start("A3", "carry", "target")
  synchronize("A3", carry_limit)
  print("batch", batch, "delivered")
end
msg.broadcast("stop", {batches: batches})
