-- A model for a host application: it grows the host's mesh
-- (sprout.host_mesh()), or a sphere of its own when run with `sprout run`.
-- A morphogen made at the top pole diffuses and speeds growth where it is.
local sprout = require "sprout"
local m = sprout.host_mesh() or sprout.sphere { radius = 1, resolution = 4 }
m:add_field("GF")
m:diffusion("GF", 0.2)
m:plus_org("GF", m:cap({ 0, 0, 1 }, 0.3))
return {
  mesh = m,
  options = { dt = 0.05, poisson = 0.3 },
  interaction = function(m)
    local G, KP, KR = m:field("GF"), m:field("KPAR"), m:field("KPER")
    for i = 1, #G do KP[i] = 0.2 + 0.8 * G[i]; KR[i] = KP[i] end
  end,
}
