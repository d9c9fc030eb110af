initpos all default
