-- fig12c: a solid cube with one polariser, growth perpendicular to it (paper Fig. 12c).
-- Shows: a square plate: the plane perpendicular to grad POL grows, zero residual.
-- Start: cube of semidiameter 1, 4 divisions (125 vertices, 384 tets).
-- Set-up phase, t < 2: POL +ORG on x = -1, -ORG on x = +1, D 10 (linear to
-- ~1e-11), then frozen.
-- Growth: uniform kper = 1, kpar = 0 (KPAR2 never set: isotropic in the
-- plane perpendicular to grad POL) for T = 1.5.
-- Options: dt 0.1, stop 3.5 (20 set-up + 15 growth steps), exponential, nu 0.3.
-- Measured: box 2 x 8.963378 x 8.963378 (2 e^{1.5}) to < 1e-6 relative; max
-- residual strain rate 5.8e-10, set by the solver's tolerance.
-- Cost: 125 vertices, 35 steps, 0.15 s. Without refinement: min quality 0.39
-- at the end; above 0.1 to T = 3.5.
-- Run: build/sprout run models/fig12c_cube_kper.lua -o /tmp/fig12c_cube_kper
local sprout = require "sprout"

local T_SETUP, T_GROW, DT = 2.0, 1.5, 0.1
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
    m:field("KPAR"):fill(0); m:field("KPER"):fill(1) -- KPAR2 never set: kperp = kper
  end,
}
