macro İnc
move 1 by 10
end
inc
INC 2
# The Nexus compares macro names with Java's equalsIgnoreCase: the capital dotted I (U+0130) lower-cases to `i`, so `İnc`, `inc` and `INC` are one macro.
