move all to initpos
