# rsx: --target emit
# V26: restart is a recognised command.
restart                                      # recognised keyword; args/effect uncertain
