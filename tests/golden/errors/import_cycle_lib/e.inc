import "c.inc"
func fe() return fc() end
