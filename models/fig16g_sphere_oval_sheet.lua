-- fig16g: a sphere with two polarisers grows into an oval sheet (paper Fig. 16g).
-- Shows: an oval sheet: long along grad POL2 (x), thin along grad POL (z).
-- Start: unit sphere, resolution 4 (821 vertices, 3,480 tets).
-- Set-up phase, t < 2: POL +ORG on the horizontal midplane, D 1, decay 1;
-- POL2 +ORG2 within 0.3 of (-1, 0, 0), -ORG2 within 0.3 of (1, 0, 0), D 1;
-- then both frozen, and POL replaced by sign(z0) (1 - POL) (as fig13c
-- kpar): the same polarity axis, no peak at the midplane. With the peak,
-- the elements spanning the midplane (inside 0.6 of the extents) had their
-- polarity a median 22.3 degrees off the normal at T = 3 (90th percentile
-- 70.9; folded: 1.8, 4.4), so kpar2 and kper grew the sheet in thickness
-- (specified rate along the normal 0.074 there, folded 0.011, for kpar = 0):
-- 2.13 thick inside, 2.22 at the rim, 2.71 in all (thickness / width 0.18).
-- Growth: uniform kpar = 0, kpar2 = 1 > kper = 0.7, T = 3 (with kper 0.5 the
-- sheet was 8.8 wide and 2.8 thick: a thick strip, not a sheet).
-- Options: dt 0.1, stop 5 (20 set-up + 30 growth steps), exponential, nu 0.3.
-- Refinement: refine = 1, refine_length 1.2, elide = 1, elide_ratio 3.
-- Measured (tests/scenes/check_fig16.py, last stage): extents 35.47 (x), 15.95
-- (y), 2.09 (z): thickness / width 0.13; median thickness inside 0.6 of the
-- outline 1.87 (0.117 of the width), at the rim 1.86; outline 0.034 from its
-- best-fit ellipse (the ends are more pointed than an ellipse's). Inside
-- thickness 1.87-1.89 with dt 0.05 or refine_length 0.8. Grown to T = 3.5:
-- thickness / width 0.117 (inside 0.086), 46,037 tets, 4.6 s user CPU.
-- Cost: 3,480 -> 20,256 tets (4,550 vertices), 50 steps, 2.9 s user CPU
-- (median of 3; 2.5 s without the fold); min quality 0.175 (step 44,
-- tests/lua/refined_scenes.lua).
-- Run: build/sprout run models/fig16g_sphere_oval_sheet.lua -o /tmp/fig16g_sphere_oval_sheet
local sprout = require "sprout"

-- Parameters (`--params` lists them): the experiments above, e.g.
-- `--param t_grow=3.5`, `--param fold=false`.
local P = sprout.params {
  kpar2 = { 1, "growth rate along the POL2 gradient" },
  kper = { 0.7, "growth rate perpendicular to both gradients" },
  t_grow = { 3.0, "growth time after the set-up phase" },
  fold = { true, "replace the frozen POL by sign(z0) (1 - POL)" },
}
local T_SETUP, T_GROW, DT = 2.0, P.t_grow, 0.1
local KPAR, KPAR2, KPER = 0, P.kpar2, P.kper -- kpar = 0, kpar2 = 1 > kper = 0.7
-- refinement: split edges longer than REFINE_LENGTH (current units), collapse
-- the shortest edge of elements whose largest face > ELIDE_RATIO x smallest
local REFINE_LENGTH, ELIDE_RATIO = 1.2, 3
local m = sprout.sphere { radius = 1, resolution = 4 }
-- POL: +ORG on the horizontal midplane (the lattice vertices of z = 0), diffusion and decay
m:plus_org("POL", m:slab({ 0, 0, 1 }, 0, 0.01))
m:diffusion("POL", 1)
m:decay("POL", 1)
-- POL2: +ORG2 and -ORG2 in small regions at opposite points of the equator, diffusion
m:plus_org("POL2", m:near({ -1, 0, 0 }, 0.3))
m:minus_org("POL2", m:near({ 1, 0, 0 }, 0.3))
m:diffusion("POL2", 1)

local growing = false
return {
  mesh = m,
  options = { dt = DT, stop = T_SETUP + T_GROW, steps = 0, poisson = 0.3,
              growth_mode = "exponential", retention = 0,
              refine = 1, refine_length = REFINE_LENGTH, elide = 1, elide_ratio = ELIDE_RATIO },
  interaction = function(m, t, dt, step)
    if t < T_SETUP - 1e-6 or growing then return end -- set-up phase: growth off, POL and POL2 diffuse
    growing = true
    m:freeze("POL"); m:freeze("POL2") -- the patterns are now carried with the tissue
    -- POL' = sign(z0) (1 - POL): the same polarity axis in every element
    -- (growth depends on the axis only), without the peak at the source
    -- plane, where the elements straddling it (two vertices on it, one to
    -- a side) get a sideways P1 gradient, so that kpar2 and kper thicken
    -- the sheet there (as fig13c kpar's flange)
    if P.fold then
      local F = m:field("POL")
      for i = 1, m:nvertices() do
        local _, _, z = m:initial_position(i)
        F[i] = (z < 0 and -1 or 1) * (1 - F[i])
      end
    end
    m:field("KPAR"):fill(KPAR); m:field("KPAR2"):fill(KPAR2); m:field("KPER"):fill(KPER)
  end,
}
