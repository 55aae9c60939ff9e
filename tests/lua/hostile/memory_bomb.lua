-- a rule that keeps everything it makes
local sprout = require "sprout"
local keep = {}
return {
  mesh = sprout.cube { divisions = 2 },
  options = { steps = 2 },
  interaction = function(m, t, dt, step)
    for i = 1, math.huge do keep[#keep + 1] = string.rep("x", 1 << 20) .. i end
  end,
}
