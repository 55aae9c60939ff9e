-- fig17: the leaf of fig16h-i, grown to a primordium, forms a solid outgrowth (kanadi1 kanadi2; paper Fig. 17).
-- Shows: a solid dome-shaped outgrowth on the leaf's upper surface, centred on a
-- +ORG strand for POL that runs from the site down to the midplane.
-- Start: unit sphere, resolution 3 (387 vertices, 1,536 tets).
-- Phase 0, t < 2 (growth off): fig16h-i's set-up (POL +ORG on the midplane,
-- D 1, decay 1; POL2 +ORG2 / -ORG2 within 0.3 of (-1, 0, 0) / (1, 0, 0), D 1).
-- Phase 1, T_PRIM = 1.5: the leaf grows as fig16h-i (kpar 0, kpar2 1, kper
-- graded 0 -> 1 along the initial x), to a primordium about 9 x 5 x 2.3.
-- Phase 2, T_SETUP2 = 1 (growth off): the site = the highest surface vertex
-- within 0.5 of (60% of the length, y = 0); the strand = the vertices within
-- R_STRAND 0.35 of the vertical segment from the site down to the midplane
-- (marked in the field STRAND). POL: +ORG on the strand and again on the
-- midplane, D 1, decay 1; POL2: -ORG at the site (the upper-surface vertices
-- within R_SITE 0.5: planar polarity converges there) and its two organisers
-- again, D 1. Then both frozen.
-- Phase 3, T_OUT = 2: kpar 0; the leaf's own kpar2 and kper are scaled by
-- SLOW 0.5 (the primordium slows), and raised linearly towards 1 on the strand
-- within R_OUT 1.5 of it, above the midplane only (every rate stays <= 1, so
-- growth per step <= 10.5%). Raised on both sides of the midplane, the growth
-- below it also pushed the lower surface down (the leaf bowed) and the
-- outgrowth was a dome only 0.53 leaf thicknesses high.
-- Options: dt 0.1, stop 6.5 (20 + 15 + 10 + 20 steps), exponential, nu 0.3.
-- Refinement: refine = 1, refine_length 0.8, elide = 1, elide_ratio 3 (as the
-- fig16 models).
-- Measured (tests/scenes/check_fig16.py, last stage): extents 18.51, 9.15,
-- 5.64; highest surface point in rings r = 0-1, 1-2, ... around the strand
-- 3.93 3.95 3.40 2.21 1.44 1.42 1.32 ...; the outgrowth rises 2.50 above the
-- upper surface at r = 4-8, 1.21 x the leaf's thickness there (2.07); its apex
-- is 1.14 from the strand.
-- Cost: 1,536 -> 24,654 tets (5,232 vertices), 65 steps, 3.2 s CPU; min quality
-- 0.230 (tests/lua/refined_scenes.lua).
-- Run: build/sprout run models/fig17_kanadi_outgrowth.lua -o /tmp/fig17_kanadi_outgrowth
local sprout = require "sprout"

-- Parameters (`--params` lists them): the experiments of docs/scenes.md,
-- e.g. `--param r_out=0.8`, `--param raise=kper`.
local P = sprout.params {
  t_out = { 2.0, "growth time of the outgrowth phase" },
  slow = { 0.5, "the leaf's own rates are scaled by this after initiation" },
  r_out = { 1.5, "the rates are raised to 1 within this distance of the strand (current units)" },
  r_strand = { 0.35, "radius of the +ORG strand" },
  strand_value = { 1, "value POL is clamped to on the strand" },
  raise = { "both", "which rates are raised around the strand: both, kpar2, kper" },
}
assert(P.raise == "both" or P.raise == "kpar2" or P.raise == "kper",
       "fig17: raise must be both, kpar2 or kper, not " .. tostring(P.raise))
local T_SETUP, T_PRIM, T_SETUP2, T_OUT, DT = 2.0, 1.5, 1.0, P.t_out, 0.1
local KPAR2, KPER_MAX = 1, 1       -- the leaf (fig16h-i): kpar = 0, kpar2 = 1, kper graded 0 -> 1 along x
local SLOW = P.slow                -- after initiation the leaf's own rates are scaled by SLOW ...
local R_OUT = P.r_out              -- ... and raised to 1 within R_OUT (current units) of the strand
local R_STRAND, R_SITE = P.r_strand, 0.5 -- strand radius; radius of the -ORG2 site on the surface
local X_SITE = 0.6                 -- the site: on the upper surface, at 60% of the leaf's length from the base
-- refinement: split edges longer than REFINE_LENGTH (current units), collapse
-- the shortest edge of elements whose largest face > ELIDE_RATIO x smallest
local REFINE_LENGTH, ELIDE_RATIO = 0.8, 3
local m = sprout.sphere { radius = 1, resolution = 3 }
-- POL: +ORG on the horizontal midplane (the lattice vertices of z = 0), diffusion and decay
local function midplane(m) return m:slab({ 0, 0, 1 }, 0, 0.01) end
local function org2_plus(m) return m:near({ -1, 0, 0 }, 0.3) end
local function org2_minus(m) return m:near({ 1, 0, 0 }, 0.3) end
m:plus_org("POL", midplane(m))
m:diffusion("POL", 1)
m:decay("POL", 1)
-- POL2: +ORG2 and -ORG2 in small regions at opposite points of the equator, diffusion
m:plus_org("POL2", org2_plus(m))
m:minus_org("POL2", org2_minus(m))
m:diffusion("POL2", 1)
m:add_field("STRAND") -- marker (1 on the strand), for output and the test

local function kper_leaf(x0) return KPER_MAX * math.min(1, math.max(0, (x0 + 1) / 2)) end

-- the strand: the vertical segment from the site (xs, ys, zs) down to z = zm
local site
local function strand_distance(x, y, z)
  local dz = 0
  if z > site[3] then dz = z - site[3] elseif z < site[4] then dz = site[4] - z end
  return math.sqrt((x - site[1]) ^ 2 + (y - site[2]) ^ 2 + dz * dz)
end

local phase = 0
return {
  mesh = m,
  options = { dt = DT, stop = T_SETUP + T_PRIM + T_SETUP2 + T_OUT, steps = 0, poisson = 0.3,
              growth_mode = "exponential", retention = 0,
              refine = 1, refine_length = REFINE_LENGTH, elide = 1, elide_ratio = ELIDE_RATIO },
  interaction = function(m, t, dt, step)
    if phase == 0 and t >= T_SETUP - 1e-6 then -- the leaf grows (fig16h-i)
      phase = 1
      m:freeze("POL"); m:freeze("POL2")
      m:field("KPAR"):fill(0); m:field("KPAR2"):fill(KPAR2)
      local K = m:field("KPER")
      for i = 1, m:nvertices() do K[i] = kper_leaf((m:initial_position(i))) end
    elseif phase == 1 and t >= T_SETUP + T_PRIM - 1e-6 then -- the primordium: initiate the outgrowth
      phase = 2
      m:field("KPAR"):fill(0); m:field("KPAR2"):fill(0); m:field("KPER"):fill(0) -- growth off while the patterns form
      local X, Y, Z = m:coords()
      local xlo, xhi = math.huge, -math.huge
      for i = 1, #X do xlo, xhi = math.min(xlo, X[i]), math.max(xhi, X[i]) end
      local xs = xlo + X_SITE * (xhi - xlo)
      -- the site: the highest surface vertex within 0.5 of (xs, 0)
      local best, zs = nil, -math.huge
      for i = 1, #X do
        if m:on_surface(i) and (X[i] - xs) ^ 2 + Y[i] ^ 2 <= 0.25 and Z[i] > zs then best, zs = i, Z[i] end
      end
      local zm = 0 -- the midplane's height under the site: mean z of the midplane's vertices near it
      local n = 0
      for _, i in ipairs(midplane(m)) do
        if (X[i] - X[best]) ^ 2 + (Y[i] - Y[best]) ^ 2 <= 1 then zm, n = zm + Z[i], n + 1 end
      end
      zm = n > 0 and zm / n or 0
      site = { X[best], Y[best], zs, zm }
      local strand = m:vertices_where(function(x, y, z) return strand_distance(x, y, z) <= R_STRAND end, "current")
      local conv = m:vertices_where(function(x, y, z)
        return z > zm and (x - site[1]) ^ 2 + (y - site[2]) ^ 2 + (z - zs) ^ 2 <= R_SITE ^ 2 end, "current")
      m:field("STRAND"):fill(1, strand)
      -- POL: the midplane +ORG again, and the strand +ORG; POL2: its organisers again,
      -- and the -ORG at the site (planar polarity converges there)
      m:plus_org("POL", midplane(m)); m:plus_org("POL", strand, P.strand_value)
      m:diffusion("POL", 1); m:decay("POL", 1)
      m:plus_org("POL2", org2_plus(m)); m:minus_org("POL2", org2_minus(m)); m:minus_org("POL2", conv)
      m:diffusion("POL2", 1)
    elseif phase == 2 and t >= T_SETUP + T_PRIM + T_SETUP2 - 1e-6 then -- the outgrowth grows
      phase = 3
      m:freeze("POL"); m:freeze("POL2")
      local X, Y, Z = m:coords()
      local K2, KP = m:field("KPAR2"), m:field("KPER")
      for i = 1, #X do
        local f = math.max(0, 1 - strand_distance(X[i], Y[i], Z[i]) / R_OUT)
        if Z[i] < site[4] then f = 0 end -- only above the midplane: the outgrowth lifts the upper surface and does not bow the leaf
        local k2, kp = SLOW * KPAR2, SLOW * kper_leaf((m:initial_position(i)))
        K2[i] = P.raise == "kper" and k2 or k2 + (1 - k2) * f
        KP[i] = P.raise == "kpar2" and kp or kp + (1 - kp) * f
      end
      m:field("KPAR"):fill(0)
    end
  end,
}
