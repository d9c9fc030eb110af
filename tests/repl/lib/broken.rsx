func reach(p)
  return p +
