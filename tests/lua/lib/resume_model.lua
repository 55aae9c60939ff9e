-- A model for the resumption test (tests/resume.sh): a sphere of 2,000+
-- vertices (the AMG path for both the elastic and the diffusion solves),
-- refined as it grows, a morphogen M that diffuses, decays, is produced
-- near the equator and clamped at the north pole, growth along a polariser
-- gradient (so the tissue turns and retained residual strain rotates),
-- retention 0.5 and stiffer elements in the south. The interaction
-- function changes the growth from step 6 on, reading the last step's
-- outputs, so the run depends on all of that state. 10 steps, a stage
-- every 2: the stale elastic hierarchy is renewed at steps 3 and 7 (CG
-- slowed down: amg_refresh_iterations 16) and after the refinement of
-- step 9, so states hold a renewal pending, one done, and none valid.
local sprout = require "sprout"

local m = sprout.sphere { radius = 1, resolution = 6 }
m:add_field("M")
m:plus_org("M", m:cap({ 0, 0, 1 }, 0.2))
m:diffusion("M", 0.05)
m:decay("M", 0.5)
local P = m:production("M")
for i = 1, m:nvertices() do
  local x, y, z = m:initial_position(i)
  if math.abs(z) < 0.2 then P[i] = 0.5 end
end
for e = 1, m:nelements() do
  local a = m:element(e)
  local _, _, z = m:initial_position(a)
  if z < -0.5 then m:set_young(e, 3) end
end

return {
  mesh = m,
  options = { dt = 0.05, steps = 10, output_every = 2, poisson = 0.3, retention = 0.5,
              refine = 1, refine_length = 0.275, amg_refresh_iterations = 16,
              growth_mode = "exponential" },
  interaction = function(m, t, dt, step)
    local M, KPAR, KPER, POL = m:field("M"), m:field("KPAR"), m:field("KPER"), m:field("POL")
    local X, Y, Z = m:initial_coords()
    local u = step >= 6 and m:displacement_rate(1) or 0
    for i = 1, #M do
      POL[i] = X[i]
      KPAR[i] = 0.8 * M[i] + 0.2
      KPER[i] = 0.1 + 0.05 * u
    end
  end,
}
