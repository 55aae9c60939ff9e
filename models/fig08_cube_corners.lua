-- fig08: non-uniform isotropic growth of a cube (paper Fig. 8).
-- Shows: growth is zero from the centre out to the face centres (r <= 1)
-- and rises linearly with r to 1 at the corners (r = sqrt 3): the corners
-- protrude, and unlike the sphere with radial growth (fig06b) the tissue
-- rotates: vorticity is non-zero (largest along the edges between corners).
-- Start: cube of semidiameter 1, 8 divisions (729 vertices, 3,072 tets):
-- enough for the corner regions (r > 1) to span several elements.
-- Growth: KPAR = KPAR2 = KPER = g(r), r the initial distance from the
-- centre, set once (the pattern moves with the tissue).
-- Options: dt 0.1 (at most 10% per step at the corners), to t = 1.5
-- (15 steps), exponential, nu 0.3. The corners grow e^1.5 = 4.5x.
-- Measured (tests/lua/scenes_isotropic.lua): corner / face-centre distance
-- from the centre rises from 1.73 to 3.05; RMS |vorticity| 0.33 of the RMS
-- growth rate (fig06b's rule on a 2,397-vertex sphere: 0.017, which is
-- discretisation noise).
-- Cost: 729 vertices, 15 steps, 0.38 s.
local sprout = require "sprout"

return {
  mesh = sprout.cube { semidiameter = 1, divisions = 8 },
  options = { dt = 0.1, stop = 1.5, steps = 0, poisson = 0.3, growth_mode = "exponential" },
  interaction = function(m, t, dt, step)
    if step > 1 then return end
    local X, Y, Z = m:initial_coords()
    local rmax = math.sqrt(3)
    m:growth(function(i)
      local r = math.sqrt(X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2)
      return r <= 1 and 0 or (r - 1) / (rmax - 1)
    end, function(i) return m:field("KPAR")[i] end, function(i) return m:field("KPAR")[i] end)
  end,
}
