local function make_adder(k)
  return function(x) return x + k end
end
local function twice(f, x)
  return f(f(x))
end
local adders = {}
for i = 0, 9 do adders[i] = make_adder(i) end
local total = 0
for i = 1, 400000 do
  local f = adders[i % 10]
  total = total + f(i)
end
for i = 1, 300000 do
  total = total + twice(adders[i % 10], i)
end
print(total)
