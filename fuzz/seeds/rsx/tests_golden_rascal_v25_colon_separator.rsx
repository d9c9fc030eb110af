# rsx: --target emit
# V25: ':' separates commands like ';' (accepted, never emitted).
move 1 to 0: move 2 to 0                     # ':' separator (host accepts; don't emit)
