import "d.inc"
func fc() return fd() end
