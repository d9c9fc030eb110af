# An anonymous function passed as an argument, or written in a list or
# map, may have a body of several lines: inside its func ... end, newlines
# separate statements again although the func sits inside brackets.
func apply(f, v) return f(v) end
print(apply(func (x)
  let y = x + 1
  if y > 3 then
    return y * 2
  end
  return y
end, 3))
let handlers = {
  greet: func (name)
    let text = "hello " +
      name
    print(text)
  end,
  keys: [func () return {end: 1, if: 2} end]
}
handlers.greet("arm")
print(handlers.keys[0]().end)
