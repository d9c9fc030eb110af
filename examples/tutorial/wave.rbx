# A plain Robix Rascal script of docs/tutorial.md: what the Robix Nexus
# runs. No variables and no loops, but macros and repeat counts.
macro wave
move 3 to 600
move 3 to -600
end
maxspd 3 200
wave 3
move 3 to 0
