-- fig10d-f: isotropic growth of a sphere from a north-pole source (paper Fig. 10d-f).
-- Shows: an egg, blunt end up: the tissue near the source grows most.
-- Start: unit sphere, resolution 4 (821 vertices, 3,480 tets).
-- Set-up phase, t < 2 (growth off, no elastic solves): growth factor GF
-- clamped at 1 on a small north-pole cap (33 vertices, depth 0.15), D 0.5,
-- decay 2 (decay length 0.5). Then GF is frozen (m:freeze: fixed in the
-- tissue) and growth is isotropic at rate GF (1 at the source).
-- Options: dt 0.1, stop 3.5 (20 set-up + 15 growth steps), exponential,
-- nu 0.3, no residual retention.
-- Measured: height 3.71, width 3.12; volume above the mid-height / below
-- 1.30; long axis vertical; max residual rate 0.22. (Grown longer, past
-- t ~ 4, the fast-growing top swells into a ball that dominates the form.)
-- Cost: 821 vertices, 35 steps, 0.46 s. Without refinement: min quality 0.44
-- at the end; above 0.1 to t = 7.3.
-- Run: build/sprout run models/fig10d_sphere_pole_source.lua -o /tmp/fig10d_sphere_pole_source
local sprout = require "sprout"

local T_SETUP, T_GROW, DT = 2.0, 1.5, 0.1
local m = sprout.sphere { radius = 1, resolution = 4 }
local GF = m:add_field("GF") -- the growth factor
m:plus_org("GF", m:cap({ 0, 0, 1 }, 0.15)) -- source: a small cap at the north pole
m:diffusion("GF", 0.5)
m:decay("GF", 2) -- decay length sqrt(D/a) = 0.5

local growing = false
return {
  mesh = m,
  options = { dt = DT, stop = T_SETUP + T_GROW, steps = 0, poisson = 0.3,
              growth_mode = "exponential", retention = 0 },
  interaction = function(m, t, dt, step)
    if t < T_SETUP - 1e-6 or growing then return end -- set-up phase: growth off, GF diffuses
    growing = true
    m:freeze("GF") -- the gradient is now fixed in the tissue
    local KP, KP2, KR = m:field("KPAR"), m:field("KPAR2"), m:field("KPER")
    for i = 1, #GF do KP[i], KP2[i], KR[i] = GF[i], GF[i], GF[i] end -- isotropic, rate = GF (1 at the source)
  end,
}
