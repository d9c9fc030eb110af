# rsx: check
# Indirect macro recursion through a chain of macros is an error too.
macro a; b; end
macro b; c 2; end
macro c; a; end
macro fine; b2; end
macro b2; end
