-- fig12b: anisotropic growth of a solid cube with one polariser (paper Fig. 12b).
-- Shows: an elongated block, stretched along grad POL only, zero residual.
-- Start: cube of semidiameter 1, 4 divisions (125 vertices, 384 tets).
-- Set-up phase, t < 2 (growth off): POL +ORG (1) on the face x = -1, -ORG (0)
-- on x = +1, D 10, so that after 20 implicit steps the profile is linear to
-- ~1e-11 (with D 1 the transient left gives a residual strain rate 6e-4,
-- measured); then POL is frozen.
-- Growth: uniform kpar = 1, kper = 0 (KPAR2 never set) for T = 1.5.
-- Options: dt 0.1, stop 3.5 (20 set-up + 15 growth steps), exponential, nu 0.3.
-- Measured: box 8.963378 x 2 x 2 = 2 e^{1.5} x 2 x 2 to < 1e-6 relative;
-- max residual strain rate 5.1e-10, set by the
-- solver's tolerance (default solver: CG on a stale Cholesky factor).
-- Cost: 125 vertices, 35 steps, 0.07 s. Without refinement: min quality 0.24
-- at the end (the affine stretch is exact whatever the quality); above 0.1
-- to T = 2.1 (length 16.3).
-- Run: build/sprout run models/fig12b_cube_kpar.lua -o /tmp/fig12b_cube_kpar
-- Parameters: `--param kpar=2`, `--param kper=0.5` (`--params` lists them).
local sprout = require "sprout"

local P = sprout.params {
  kpar = { 1, "growth rate along grad POL" },
  kper = { 0, "growth rate across grad POL" },
  t_grow = { 1.5, "growth time after the set-up phase" },
}
local T_SETUP, T_GROW, DT = 2.0, P.t_grow, 0.1
local m = sprout.cube { semidiameter = 1, divisions = 4 }
m:plus_org("POL", m:face("x", "-"))
m:minus_org("POL", m:face("x", "+"))
m:diffusion("POL", 10)

local growing = false
return {
  mesh = m,
  options = { dt = DT, stop = T_SETUP + T_GROW, steps = 0, poisson = 0.3,
              growth_mode = "exponential", retention = 0 },
  interaction = function(m, t, dt, step)
    if t < T_SETUP - 1e-6 or growing then return end -- set-up phase: growth off, POL diffuses
    growing = true
    m:freeze("POL") -- the linear pattern is now carried with the tissue
    m:field("KPAR"):fill(P.kpar); m:field("KPER"):fill(P.kper) -- KPAR2 never set: kperp = kper
  end,
}
