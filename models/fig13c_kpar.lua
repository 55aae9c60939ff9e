-- fig13c (kpar): anisotropic growth of a sphere, POL source on the equatorial midplane, diffusion and decay (paper Fig. 13c).
-- Shows: a long ellipsoid along the polar axis (pointed at both ends).
-- Start: unit sphere, resolution 3 (387 vertices, 1,536 tets).
-- Set-up phase, t < 2: POL +ORG on the equatorial midplane (the lattice vertices
-- of z = 0), D 1, decay 1; then frozen, and replaced by sign(z0) (1 - POL):
-- the same polarity axis in every element (growth depends on the axis
-- only), without the peak at the source plane. At a symmetric peak the
-- elements straddling the plane (two vertices on it, one either side)
-- get a sideways P1 gradient; with the peak left in, half of the 224
-- elements of the midplane layer had polarity more than 45 degrees from
-- the axis and grew a flange: section radius 2.0x the shaft's at T = 3.
-- Growth: uniform kpar = 1, kper = 0, T = 2.5 (at T = 3 the tips swell
-- into knobs: section radius at 95% of the half-length 0.44 of the largest).
-- At T = 2.5 the tips measure 0.13-0.25 with dt 0.025-0.1, refine_length
-- 0.4-0.8, resolution 3-5 or no elision; at T = 3 the same changes scatter
-- them over 0.14-0.59 with no trend (docs/scenes.md, "What still falls
-- short"): no setting of the model keeps them pointed to T = 3.
-- Options: dt 0.1, stop 4.5 (20 set-up + 25 growth steps), exponential, nu 0.3.
-- Refinement: refine = 1, refine_length 0.8 (split edges longer than 0.8, current
-- units), elide = 1, elide_ratio 3 (collapse the shortest edge of elements whose
-- largest face > 3 x the smallest; the default 10 let min quality fall to 0.05).
-- Measured (tests/scenes/check_fig13.py): length / width 9.8; midplane section
-- radius 1.04 of the shaft's at 20-40% of the half-length (no flange); radius
-- at 95% of each half-length 0.19 and 0.14 of the largest (an ellipse: 0.31).
-- tests/lua/refined_scenes.lua: extents 24.64, 2.34, 2.31.
-- Cost: 1,536 -> 7,440 tets (1,759 vertices), 45 steps, 3.2 s; min quality 0.124 (step 45) throughout.
-- Run: build/sprout run models/fig13c_kpar.lua -o /tmp/fig13c_kpar
local sprout = require "sprout"

-- Parameters (`--params` lists them): the experiments of docs/scenes.md,
-- e.g. `--param t_grow=3 --param resolution=4`.
local P = sprout.params {
  t_grow = { 2.5, "growth time after the set-up phase" },
  resolution = { 3, "lattice cells across the sphere's radius" },
}
local T_SETUP, T_GROW, DT = 2.0, P.t_grow, 0.1
local SLAB = 0.01 -- half-width of the organiser planes: only the lattice vertices on them
-- refinement: split edges longer than REFINE_LENGTH (current units), collapse
-- the shortest edge of elements whose largest face > ELIDE_RATIO x smallest
local REFINE_LENGTH, ELIDE_RATIO = 0.8, 3
local m = sprout.sphere { radius = 1, resolution = P.resolution }
m:plus_org("POL", m:slab({ 0, 0, 1 }, 0, SLAB)) -- +ORG: the vertices of the plane z = 0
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
    -- POL' = sign(z0) (1 - POL): the same polarity axis in every element
    -- (growth depends on the axis only), but no peak at the source plane,
    -- where a symmetric P1 peak gives the straddling elements a sideways
    -- gradient (a flange 2x the shaft's width)
    local P = m:field("POL")
    for i = 1, m:nvertices() do
      local _, _, z = m:initial_position(i)
      P[i] = (z < 0 and -1 or 1) * (1 - P[i])
    end
    m:field("KPAR"):fill(1); m:field("KPER"):fill(0) -- KPAR2 never set: kperp = kper
  end,
}
