import "e.inc"
func fd() return fe() end
