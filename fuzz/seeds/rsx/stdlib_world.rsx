# world — the arena of the mobile robot: landmarks, distances, and walking.
#
# The arena comes from `--world FILE` (see examples/arena.toml) or is the
# built-in one: 2 m x 2 m, the origin, six white spots w1..w6 and the black
# target. Coordinates are metres; headings degrees clockwise from north.
#
# Native functions (always available as world.NAME):
#   dist(a, b)          straight-line distance between landmarks, metres (float)
#   direction(a, b)     compass direction from a to b: "N", "NE", "E", ... "NW"
#   travel_time(a, b)   milliseconds to walk the straight leg from a to b at the
#                       arena's speed (int); turns are not counted, so it is the
#                       time of a leg the robot already faces
#   clear(a, b)         true when the straight leg a -> b keeps clear of every
#                       white spot other than its ends
#   landmarks()         the landmark names, in the world file's order
#   landmark(name)      {name, x, y, kind} with kind "origin", "white", "black" or "plain"
#   position()          the robot's pose: {x, y, heading, at} (`at`: the landmark
#                       it stands on, or nil)
#   here()              the landmark the robot stands on, or nil
#   goto(name [, f])    turns and steps along the straight leg with the
#                       program's gait macros (the world file names them),
#                       re-aiming on the way, until the robot stands on the
#                       landmark; returns the landmarks passed, ending with
#                       `name`; calls f(landmark) as each one is reached

# The landmark nearest to the robot, with its distance: {name, dist}.
func nearest()
  let p = position()
  let best = nil
  for name in landmarks() do
    let l = landmark(name)
    let d = sqrt((l.x - p.x) * (l.x - p.x) + (l.y - p.y) * (l.y - p.y))
    if best == nil or d < best.dist then
      best = {name: name, dist: d}
    end
  end
  return best
end
