# pinned is 1 when the servo sits at minpos or maxpos.
move 1 to maxpos
print(pos(1), prop(1, "pinned"))
move 1 to 0
print(pos(1), prop(1, "pinned"))
move 1 to minpos
print(pos(1), prop(1, "pinned"))
