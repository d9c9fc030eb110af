# Arena navigation (examples/navigate.rsx): landmarks as states, white spots
# penalized, the black target as goal; the learned path is walked.
import "../../../examples/navigate.rsx"
