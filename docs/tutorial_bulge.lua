-- bulge.lua: a sphere that grows fastest where a morphogen made at its
-- top pole reaches.
local sprout = require "sprout"
local P = sprout.params { rate = { 1.0, "growth rate where GF is 1" } }

local m = sprout.sphere { radius = 1, resolution = 6 }
m:add_field("GF")
m:diffusion("GF", 0.1)                     -- spreads through the tissue
m:decay("GF", 0.5)                         -- and decays
m:plus_org("GF", m:cap({ 0, 0, 1 }, 0.3))  -- made (held at 1) in a polar cap

return {
  mesh = m,
  options = { dt = 0.05, stop = 1.0 },
  interaction = function(m, t, dt, step)
    local G, KP, KR = m:field("GF"), m:field("KPAR"), m:field("KPER")
    for i = 1, #G do
      local k = 0.1 + P.rate * G[i]        -- isotropic growth, faster with GF
      KP[i], KR[i] = k, k
    end
  end,
}
