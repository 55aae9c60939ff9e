-- fig16h-i: fig16g with kper graded left -> right: a leaf with a slender taper (paper Fig. 16h, i).
-- Shows: a leaf along x whose width rises steadily from a narrow base (the
-- +ORG2 end, x = -1) to its widest at 70% of the length, then a rounded tip.
-- Start: unit sphere, resolution 3 (387 vertices, 1,536 tets).
-- Set-up phase, t < 2: as fig16g (POL +ORG on the midplane, D 1, decay 1; POL2
-- +ORG2 within 0.3 of (-1, 0, 0), -ORG2 within 0.3 of (1, 0, 0), D 1); then frozen.
-- Growth: kpar = 0, kpar2 = 1, kper = (x0 + 1) / 2 (initial x: 0 at the base, 1 at the
-- tip; set once, carried with the tissue), T = 2.5.
-- Options: dt 0.1, stop 4.5 (20 set-up + 25 growth steps), exponential, nu 0.3.
-- Refinement: refine = 1, refine_length 0.8 (split edges longer than 0.8, current
-- units), elide = 1, elide_ratio 3 (collapse the shortest edge of elements whose
-- largest face > 3 x the smallest; the default 10 let min quality fall to 0.05).
-- Measured (tests/lua/refined_scenes.lua): extents 18.97, 8.81, 2.66; width (y-extent of 20 slices along x) from the
-- base 1.12 1.87 2.57 2.83 3.79 ... widest 8.80 at slice 14; mean width of the
-- base quarter / the tip quarter 0.35.
-- Cost: 1,536 -> 18,950 tets (4,119 vertices), 45 steps, 1.7 s; min quality 0.196 throughout.
-- Run: build/sprout run models/fig16h_leaf_taper.lua -o /tmp/fig16h_leaf_taper
-- Parameters (`--params` lists them; e.g. a mutant with `--param kper_max=0.5`,
-- a series with `--sweep kper_max=0.5,1,2`): the growth rates and the growth time.
local sprout = require "sprout"

local P = sprout.params {
  kpar = { 0, "growth rate along the POL gradient" },
  kpar2 = { 1, "growth rate along the POL2 gradient" },
  kper_max = { 1, "kper at the tip (x = 1); it falls linearly to 0 at the base (x = -1)" },
  t_grow = { 2.5, "growth time after the set-up phase" },
}
local T_SETUP, T_GROW, DT = 2.0, P.t_grow, 0.1
local KPAR, KPAR2, KPER_MAX = P.kpar, P.kpar2, P.kper_max -- kper graded 0 (x = -1, +ORG2) -> KPER_MAX (x = 1)
-- refinement: split edges longer than REFINE_LENGTH (current units), collapse
-- the shortest edge of elements whose largest face > ELIDE_RATIO x smallest
local REFINE_LENGTH, ELIDE_RATIO = 0.8, 3
local m = sprout.sphere { radius = 1, resolution = 3 }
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
    m:field("KPAR"):fill(KPAR); m:field("KPAR2"):fill(KPAR2)
    -- kper graded left -> right in the initial x: 0 at the base (+ORG2 end), KPER_MAX at the tip
    local K = m:field("KPER")
    for i = 1, m:nvertices() do
      local x0 = m:initial_position(i)
      K[i] = KPER_MAX * math.min(1, math.max(0, (x0 + 1) / 2))
    end
  end,
}
