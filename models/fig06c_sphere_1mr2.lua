-- fig06c: isotropic growth at rate 1 - r^2 in a unit sphere (paper Fig. 6c),
-- r the initial distance from the centre.
-- Shows: the sphere stays spherical; the core is in residual compression and
-- the surface in residual tension (residual_strain_rate = (eps* - sym grad u)/dt
-- has positive trace in the core: compression; negative near the surface). First-step radial displacement
-- rate u(r) = 0.6 r - 0.2 r^3 (nu = 0): relative RMS error 0.92% at this
-- mesh size (2,397 vertices), 0.31% at 10,081 (tests/lua/fig06_exact.lua).
-- Start: unit sphere, resolution 6 (2,397 vertices, 11,400 tets).
-- Run: dt 0.1 (at most 10% growth per step), to t = 1 (10 steps).
-- Cost: 0.60 s (wall time of `build/sprout run`, two threads, output every step).
local sprout = require "sprout"

return {
  mesh = sprout.sphere { radius = 1, resolution = 6 },
  options = { dt = 0.1, stop = 1, poisson = 0 },
  interaction = function(m, t, dt, step)
    if step > 1 then return end -- set once; the pattern then moves with the tissue
    local X, Y, Z = m:initial_coords()
    local KP, KP2, KR = m:field("KPAR"), m:field("KPAR2"), m:field("KPER")
    for i = 1, #X do
      local g = 1 - (X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2)
      KP[i], KP2[i], KR[i] = g, g, g
    end
  end,
}
