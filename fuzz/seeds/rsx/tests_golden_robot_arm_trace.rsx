# rsx: --trace -- 1 1 1 2
# A1 spoons a 1:1:1:2 mix (examples/arm.rsx with a ratio on the command line).
import "../../../examples/arm.rsx"
