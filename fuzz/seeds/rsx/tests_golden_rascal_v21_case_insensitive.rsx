# rsx: --target emit
# V21: keywords and value words in any case.
MOVE All To InitPos                          # case-insensitive
