-- a rule that never returns, and swallows the errors raised in it
local sprout = require "sprout"
return {
  mesh = sprout.cube { divisions = 2 },
  options = { steps = 3 },
  interaction = function(m, t, dt, step)
    m:growth(1, 1, 1)
    if step == 2 then
      while true do pcall(function() while true do end end) end
    end
  end,
}
