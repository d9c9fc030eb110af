# rsx: --target emit
# V22: indentation, empty commands and a trailing comment.
    move 1 to 0   ;;  # indentation, empty commands, trailing comment
