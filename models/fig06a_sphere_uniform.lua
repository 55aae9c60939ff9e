-- fig06a: uniform isotropic growth of a unit sphere (paper Fig. 6a).
-- Shows: the sphere stays a sphere and grows, with zero residual strain;
-- the radial displacement rate is u(r) = r (the exact solutions of docs/formulation-notes.md), reproduced to
-- round-off on any mesh (tests/lua/fig06_exact.lua).
-- Start: unit sphere, resolution 6 (2,397 vertices, 11,400 tets): uniform
-- growth is exact on any mesh, so the coarsest that looks round suffices.
-- Growth: KPAR = KPAR2 = KPER = 1, nu = 0 as in the paper's curves.
-- Run: dt 0.1 (10% per step, the paper's limit), to t = 1 (10 steps);
-- exponential mode, so the radius is e^t exactly whatever dt.
-- Cost: 2,397 vertices, 10 steps, 0.45 s (wall time of `build/sprout run`,
-- two threads, output every step).
local sprout = require "sprout"

return {
  mesh = sprout.sphere { radius = 1, resolution = 6 },
  options = { dt = 0.1, stop = 1, poisson = 0 },
  interaction = function(m, t, dt, step)
    if step > 1 then return end -- set once; the pattern then moves with the tissue
    m:field("KPAR"):fill(1)
    m:field("KPAR2"):fill(1)
    m:field("KPER"):fill(1)
  end,
}
