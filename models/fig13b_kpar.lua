-- fig13b (kpar): anisotropic growth of a sphere, POL source at the upper pole, decay, no sink (paper Fig. 13b).
-- Shows: a long pointed ellipsoid along the polar axis.
-- Start: unit sphere, resolution 3 (387 vertices, 1,536 tets).
-- Set-up phase, t < 2: POL +ORG on the 26 vertices within 0.55 of the upper
-- pole, clamped to 1 - 0.25 d/0.55 (d the distance from the pole), D 1,
-- decay 1; then frozen. With a flat clamped cap (depth 0.15) the upper tip
-- ended blunt: section radius at 95% of the half-length 0.47 of the
-- largest, against 0.20 at the lower, organiser-free end (an ellipse 0.31).
-- Growth: uniform kpar = 1, kper = 0, T = 2.5 (at T = 3 the lower tip swells
-- into a knob: 0.46). At T = 2.5 the tips measure 0.15-0.20 with dt 0.025-0.1,
-- refine_length 0.4-0.8, resolution 3-5 or no elision; at T = 3 the same
-- changes scatter them over 0.15-0.46 with no trend (docs/scenes.md, "What
-- still falls short"): no setting of the model keeps them pointed to T = 3.
-- Options: dt 0.1, stop 4.5 (20 set-up + 25 growth steps), exponential, nu 0.3.
-- Refinement: refine = 1, refine_length 0.8 (split edges longer than 0.8, current
-- units), elide = 1, elide_ratio 3 (collapse the shortest edge of elements whose
-- largest face > 3 x the smallest; the default 10 let min quality fall to 0.05).
-- Measured (tests/scenes/check_fig13.py): length / width 11.5; section radius
-- at 95% of the half-length 0.17 (source end), 0.20 (lower) of the largest.
-- tests/lua/refined_scenes.lua: extents 24.84, 2.15, 2.14.
-- Cost: 1,536 -> 7,286 tets (1,708 vertices), 45 steps, 3.8 s (machine load ~7);
-- min quality 0.170 (step 45) throughout.
-- Run: build/sprout run models/fig13b_kpar.lua -o /tmp/fig13b_kpar
local sprout = require "sprout"

-- Parameters (`--params` lists them): the experiments of docs/scenes.md,
-- e.g. `--param t_grow=3 --param resolution=4`.
local P = sprout.params {
  t_grow = { 2.5, "growth time after the set-up phase" },
  resolution = { 3, "lattice cells across the sphere's radius" },
  rho = { 0.55, "radius of the +ORG cone at the upper pole" },
}
local T_SETUP, T_GROW, DT = 2.0, P.t_grow, 0.1
-- refinement: split edges longer than REFINE_LENGTH (current units), collapse
-- the shortest edge of elements whose largest face > ELIDE_RATIO x smallest
local REFINE_LENGTH, ELIDE_RATIO = 0.8, 3
local m = sprout.sphere { radius = 1, resolution = P.resolution }
-- +ORG: the vertices within RHO of the upper pole, clamped to a cone of
-- values 1 - 0.25 d/RHO (d the distance from the pole), so that POL has a
-- gradient pointing away from the pole inside the organiser too
local RHO = P.rho
for _, i in ipairs(m:near({ 0, 0, 1 }, RHO)) do
  local x, y, z = m:initial_position(i)
  local d = math.sqrt(x * x + y * y + (z - 1) ^ 2) / RHO
  m:organiser("POL", { i }, 1 - 0.25 * d)
end
m:diffusion("POL", 1)
m:decay("POL", 1)

local growing = false
return {
  mesh = m,
  options = { dt = DT, stop = T_SETUP + T_GROW, steps = 0, poisson = 0.3,
              growth_mode = "exponential", retention = 0,
              refine = 1, refine_length = REFINE_LENGTH, elide = 1, elide_ratio = ELIDE_RATIO },
  interaction = function(m, t, dt, step)
    if t < T_SETUP - 1e-6 or growing then return end -- set-up phase: growth off, POL diffuses
    growing = true
    m:freeze("POL") -- the pattern is now carried with the tissue
    m:field("KPAR"):fill(1); m:field("KPER"):fill(0) -- KPAR2 never set: kperp = kper
  end,
}
