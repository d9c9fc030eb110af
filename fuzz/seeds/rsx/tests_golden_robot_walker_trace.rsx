# rsx: --trace
# A3 walks origin -> target -> origin in the built-in arena (examples/walker.rsx),
# pinned command by command with robot time.
import "../../../examples/walker.rsx"
