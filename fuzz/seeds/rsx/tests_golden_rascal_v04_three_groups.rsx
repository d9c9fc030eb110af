# rsx: --target emit
# V4: three groups in one coordinated move, 'to' and 'by' mixed.
move 1 to -300, 2 to 450, 3 by 100          # three groups, coordinated
