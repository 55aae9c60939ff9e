-- fig10a-c: isotropic growth of a sphere with a linear gradient bottom -> top (paper Fig. 10a-c).
-- Shows: the top comes to dominate; the base flattens and then indents (a
-- dimple at the lower pole); residual tension at the indentation,
-- compression at the sides (residual_strain_rate in the VTU).
-- Start: unit sphere, resolution 4 (821 vertices, 3,480 tets).
-- Growth: isotropic, rate (z0 + 1)/2 of the initial height z0 (0 at the
-- bottom pole, 1 at the top), set once at step 1 and then carried with the
-- tissue (no diffusion).
-- Options: dt 0.1 (<= 10% growth per step), stop 3 (30 steps), exponential
-- growth mode, nu 0.3, no residual retention.
-- Measured (tests/lua/scenes_shapes.lua): top pole +8.13, bottom pole -2.48;
-- centroid z = 1.77 (height 13.35); the lower pole lies 0.75 (5.6% of the
-- height) above the lowest point: an indented base; max residual rate 0.26.
-- Cost: 821 vertices, 30 steps, 0.64 s (wall time of
-- `build/sprout run`, two threads, output every step). Without refinement: min element
-- quality 0.35 at t = 3; the mesh stays above 0.1 to t = 5.6.
-- Run: build/sprout run models/fig10a_sphere_linear_gradient.lua -o /tmp/fig10a_sphere_linear_gradient
local sprout = require "sprout"

local T_GROW, DT = 3.0, 0.1
return {
  mesh = sprout.sphere { radius = 1, resolution = 4 },
  options = { dt = DT, stop = T_GROW, steps = 0, poisson = 0.3,
              growth_mode = "exponential", retention = 0 },
  interaction = function(m, t, dt, step)
    if step > 1 then return end -- set once; the pattern is then carried with the tissue
    local X, Y, Z = m:initial_coords()
    local KP, KP2, KR = m:field("KPAR"), m:field("KPAR2"), m:field("KPER")
    for i = 1, #Z do
      local g = (Z[i] + 1) / 2 -- 0 at the bottom pole, 1 at the top
      KP[i], KP2[i], KR[i] = g, g, g
    end
  end,
}
