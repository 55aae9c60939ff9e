-- fig16j-k: fig16g with kper = 0 near +ORG2: a leaf with a petiole (paper Fig. 16j, k).
-- Shows: a narrow stalk of nearly constant width at the +ORG2 end, then a wide blade.
-- Start: unit sphere, resolution 3 (387 vertices, 1,536 tets).
-- Set-up phase, t < 2: as fig16g; then frozen.
-- Growth: kpar = 0, kpar2 = 1, kper = 0.5, except kper = 0 within initial distance
-- R_PETIOLE = 1.2 of +ORG2's centre (-1, 0, 0) (the caption's variant; the
-- text's kpar2 = 0 there is not used), T = 3.
-- Options: dt 0.1, stop 5 (20 set-up + 30 growth steps), exponential, nu 0.3.
-- Refinement: refine = 1, refine_length 0.8 (split edges longer than 0.8, current
-- units), elide = 1, elide_ratio 3 (collapse the shortest edge of elements whose
-- largest face > 3 x the smallest; the default 10 let min quality fall to 0.05).
-- Measured (tests/lua/refined_scenes.lua): extents 28.21, 7.52, 2.66; width from the base 1.44 2.09 2.16 2.10 2.40 2.94
-- 3.28 4.42 ... widest 7.52 at slice 14 of 20: a stalk 2.1-2.4 wide over 5-25%
-- of the length (0.32 of the blade's width).
-- Cost: 1,536 -> 22,078 tets (4,854 vertices), 50 steps, 2.8 s; min quality 0.183 throughout.
-- Run: build/sprout run models/fig16j_leaf_petiole.lua -o /tmp/fig16j_leaf_petiole
local sprout = require "sprout"

local T_SETUP, T_GROW, DT = 2.0, 3.0, 0.1
local KPAR, KPAR2, KPER = 0, 1, 0.5 -- fig16g's rates, but kper = 0 within R_PETIOLE of +ORG2
local R_PETIOLE = 1.2 -- initial distance from (-1, 0, 0) where kper = 0: the petiole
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
    m:field("KPAR"):fill(KPAR); m:field("KPAR2"):fill(KPAR2); m:field("KPER"):fill(KPER)
    m:field("KPER"):fill(0, m:near({ -1, 0, 0 }, R_PETIOLE)) -- no widening near +ORG2: the petiole
  end,
}
