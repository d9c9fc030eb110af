# rsx: --target emit
# V2: jump (no speed profile) to the maxpos word.
jump 1 to maxpos
