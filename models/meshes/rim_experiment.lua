-- fig13b kper's (or fig13a kper's) rule on another start, for the
-- comparison of meshes in docs/scenes.md ("fig13a and fig13b kper on the
-- 24-fold ball"): the models' set-up, growth and refinement, with
-- elide_ratio 3 by default (what the comparison used), on
--   * the cubic-lattice sphere (sprout.sphere, resolution `res`), turned by
--     `rz` degrees about z and then by `ang` degrees about (ax, ay, az);
--   * a whole ball from gmsh (`msh`, e.g. made from ball_unstructured.geo);
--   * `sectors` copies of a gmsh sector (`msh` made from
--     ball24_sector.geo with that N), turned by 360 k / sectors degrees about z
--     and merged by position; `mirror` = true: a sector of the upper half
--     (half 1), mirrored in z = 0 as well.
-- Run (from the repository's root):
--   build/sprout run models/meshes/rim_experiment.lua --param rz=22.5 -o /tmp/rim
--   python3 models/meshes/rim_harmonics.py /tmp/rim rim_experiment
local sprout = require "sprout"
local P = sprout.params {
  case = { "b", "b: fig13b kper's rule, a: fig13a kper's" },
  msh = { "", "a gmsh .msh to start from instead of the lattice sphere" },
  sectors = { 0, "msh is one of this many sectors (0: a whole ball)" },
  mirror = { false, "the sector is of the upper half: mirror it in z = 0 too" },
  res = { 3, "lattice sphere resolution" },
  rz = { 0, "turn about z, degrees" },
  ax = { 0, "second turn: axis x" }, ay = { 0, "axis y" }, az = { 1, "axis z" },
  ang = { 0, "second turn: angle, degrees" },
  elide_ratio = { 3, "elide_ratio" },
}

local function turn(ux, uy, uz, deg)
  local n = math.sqrt(ux * ux + uy * uy + uz * uz)
  ux, uy, uz = ux / n, uy / n, uz / n
  local a = math.rad(deg)
  local c, s = math.cos(a), math.sin(a)
  local t = 1 - c
  return { { c + ux * ux * t, ux * uy * t - uz * s, ux * uz * t + uy * s },
           { uy * ux * t + uz * s, c + uy * uy * t, uy * uz * t - ux * s },
           { uz * ux * t - uy * s, uz * uy * t + ux * s, c + uz * uz * t } }
end

local function arrays(m)
  local xyz, tets = {}, {}
  for i = 1, m:nvertices() do
    local x, y, z = m:initial_position(i)
    xyz[#xyz + 1], xyz[#xyz + 2], xyz[#xyz + 3] = x, y, z
  end
  for e = 1, m:nelements() do
    local a, b, c, d = m:element(e)
    tets[#tets + 1], tets[#tets + 2], tets[#tets + 3], tets[#tets + 4] = a, b, c, d
  end
  return xyz, tets
end

local m
if P.msh == "" then
  m = sprout.sphere { radius = 1, resolution = P.res }
  local R = turn(0, 0, 1, P.rz)
  local G = turn(P.ax, P.ay, P.az, P.ang)
  local M = {}
  for i = 1, 3 do
    M[i] = {}
    for j = 1, 3 do M[i][j] = G[i][1] * R[1][j] + G[i][2] * R[2][j] + G[i][3] * R[3][j] end
  end
  if P.rz ~= 0 or P.ang ~= 0 then
    local xyz, tets = arrays(m)
    for i = 1, #xyz, 3 do
      local x, y, z = xyz[i], xyz[i + 1], xyz[i + 2]
      for r = 1, 3 do xyz[i + r - 1] = M[r][1] * x + M[r][2] * y + M[r][3] * z end
    end
    m = sprout.mesh_from_arrays(xyz, tets)
  end
else
  m = sprout.load_msh(P.msh)
  if P.sectors > 0 then -- copies merged by position (rounded to 1e-7), first come first numbered
    local sx, st = arrays(m)
    local xyz, tets, ids, n = {}, {}, {}, 0
    for _, mz in ipairs(P.mirror and { 1, -1 } or { 1 }) do
      for k = 0, P.sectors - 1 do
        local a = 2 * math.pi * k / P.sectors
        local c, s = math.cos(a), math.sin(a)
        local loc = {}
        for i = 1, #sx // 3 do
          local x, y, z = sx[3 * i - 2], sx[3 * i - 1], sx[3 * i]
          if math.sqrt(x * x + y * y) < 1e-12 then x, y = 0.0, 0.0 end
          local p = { c * x - s * y, s * x + c * y, mz * z }
          local key = string.format("%d,%d,%d", math.floor(p[1] / 1e-7 + 0.5), math.floor(p[2] / 1e-7 + 0.5),
                                    math.floor(p[3] / 1e-7 + 0.5))
          if not ids[key] then
            n = n + 1
            ids[key] = n
            xyz[3 * n - 2], xyz[3 * n - 1], xyz[3 * n] = p[1], p[2], p[3]
          end
          loc[i] = ids[key]
        end
        for e = 1, #st, 4 do
          local a1, b1, c1, d1 = loc[st[e]], loc[st[e + 1]], loc[st[e + 2]], loc[st[e + 3]]
          if mz < 0 then a1, b1 = b1, a1 end -- a mirror image: swap two to keep it positive
          tets[#tets + 1], tets[#tets + 2], tets[#tets + 3], tets[#tets + 4] = a1, b1, c1, d1
        end
      end
    end
    m = sprout.mesh_from_arrays(xyz, tets)
  end
end
print(string.format("start: %d vertices, %d tets", m:nvertices(), m:nelements()))

local RHO = 0.55
local poles = P.case == "a" and { 1, -1 } or { 1 }
for _, pz in ipairs(poles) do
  for _, i in ipairs(m:near({ 0, 0, pz }, RHO)) do
    local x, y, z = m:initial_position(i)
    local d = math.sqrt(x * x + y * y + (z - pz) ^ 2) / RHO
    m:organiser("POL", { i }, pz > 0 and 1 - 0.25 * d or 0.25 * d)
  end
end
if P.case == "a" then m:diffusion("POL", 10) else m:diffusion("POL", 1); m:decay("POL", 1) end

local growing = false
return {
  mesh = m,
  options = { dt = 0.1, stop = 4.5, steps = 0, poisson = 0.3, growth_mode = "exponential", retention = 0,
              refine = 1, refine_length = 0.8, elide = 1, elide_ratio = P.elide_ratio },
  interaction = function(m, t, dt, step)
    if t < 2 - 1e-6 or growing then return end
    growing = true
    m:freeze("POL")
    m:field("KPAR"):fill(0); m:field("KPER"):fill(1)
  end,
}
