-- fig06b: isotropic growth at rate r^2 in a unit sphere (paper Fig. 6b),
-- r the initial distance from the centre.
-- Shows: the sphere stays spherical; the core is in residual tension and
-- the surface in residual compression (residual_strain_rate = (eps* - sym grad u)/dt
-- has negative trace in the core: tension; positive near the surface). First-step radial displacement
-- rate u(r) = 0.4 r + 0.2 r^3 (nu = 0): relative RMS error 0.61% at 2,397
-- vertices and 0.20% at 10,081 (tests/lua/fig06_exact.lua); this mesh lies
-- between, about 0.3% by the observed second order.
-- Start: unit sphere, resolution 8 (5,437 vertices, 27,192 tets).
-- Run: dt 0.1 (at most 10% growth per step), to t = 1 (10 steps).
-- Cost: 0.78 s (wall time of `build/sprout run`, two threads, output every step).
local sprout = require "sprout"

return {
  mesh = sprout.sphere { radius = 1, resolution = 8 },
  options = { dt = 0.1, stop = 1, poisson = 0 },
  interaction = function(m, t, dt, step)
    if step > 1 then return end -- set once; the pattern then moves with the tissue
    local X, Y, Z = m:initial_coords()
    local KP, KP2, KR = m:field("KPAR"), m:field("KPAR2"), m:field("KPER")
    for i = 1, #X do
      local g = X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2
      KP[i], KP2[i], KR[i] = g, g, g
    end
  end,
}
