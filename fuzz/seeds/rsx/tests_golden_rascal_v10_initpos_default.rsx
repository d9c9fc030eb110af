# rsx: --target emit
# V10: 'default' restores the configured value and is emitted as written.
initpos all default
