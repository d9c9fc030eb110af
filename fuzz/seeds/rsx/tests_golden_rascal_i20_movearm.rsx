# I20: `movearm` is a word of its own in rsx (Rascal sent it to the firmware
# as a move command): with no macro of that name it is an unknown command.
movearm
