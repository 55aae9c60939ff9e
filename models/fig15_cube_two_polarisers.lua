-- fig15: doubly anisotropic growth of a cube (paper Fig. 15).
-- Shows: a block with length > height > width, zero residual.
-- Start: cube of semidiameter 1, 4 divisions (125 vertices, 384 tets).
-- Set-up phase, t < 2: POL +ORG / -ORG on the faces x = -1 / +1, POL2 +ORG2 /
-- -ORG2 on z = -1 / +1, both D 10 (linear to ~1e-11), then frozen.
-- Growth: uniform kpar 1 (along x) > kpar2 0.6 (along z) > kper 0.2 (along
-- y), for T = 1.5.
-- Options: dt 0.1, stop 3.5 (20 set-up + 15 growth steps), exponential, nu 0.3.
-- Measured: box 8.963378 x 2.699718 x 4.919206 = 2 e^{1.5}, 2 e^{0.3},
-- 2 e^{0.9} to < 1e-6 relative; max residual strain rate 7.3e-10, set by the
-- solver's tolerance (default solver: CG on a stale Cholesky factor).
-- Cost: 125 vertices, 35 steps, 0.08 s. Without refinement: min quality 0.44
-- at the end; above 0.1 to T = 3.6.
-- Run: build/sprout run models/fig15_cube_two_polarisers.lua -o /tmp/fig15_cube_two_polarisers
local sprout = require "sprout"

local T_SETUP, T_GROW, DT = 2.0, 1.5, 0.1
local KPAR, KPAR2, KPER = 1.0, 0.6, 0.2
local m = sprout.cube { semidiameter = 1, divisions = 4 }
m:plus_org("POL", m:face("x", "-"))   -- +ORG / -ORG: grad POL along x (length)
m:minus_org("POL", m:face("x", "+"))
m:plus_org("POL2", m:face("z", "-"))  -- +ORG2 / -ORG2: grad POL2 along z (height)
m:minus_org("POL2", m:face("z", "+"))
m:diffusion("POL", 10)
m:diffusion("POL2", 10)

local growing = false
return {
  mesh = m,
  options = { dt = DT, stop = T_SETUP + T_GROW, steps = 0, poisson = 0.3,
              growth_mode = "exponential", retention = 0 },
  interaction = function(m, t, dt, step)
    if t < T_SETUP - 1e-6 or growing then return end -- set-up phase: growth off, POL, POL2 diffuse
    growing = true
    m:freeze("POL"); m:freeze("POL2") -- the linear patterns are now carried with the tissue
    m:growth(KPAR, KPAR2, KPER)
  end,
}
