# A bare map key is lower case, so the doors "B" and "A" are unknown rooms;
# the hint says why.
import qlearn

let R = qlearn.rooms({A: ["B"], B: ["A"]}, "b")
