-- Prism sheets from Lua: sprout.disc{} and sprout.sheet{} (counts, exact
-- volumes, the seeded perturbation repeatable and bounded), uniform
-- isotropic growth of a perturbed disc exact, refinement refused on a
-- prism mesh with the message docs/meshes.md gives, bad arguments refused.
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end
local function noop() end

local n, R, T = 4, 1.5, 0.2
local d = sprout.disc { radius = R, thickness = T, resolution = n }
check(d:nvertices() == 2 * (1 + 3 * n * (n + 1)), "disc vertices " .. d:nvertices())
check(d:nelements() == 6 * n * n, "disc prisms " .. d:nelements())
local V = 0
for e = 1, d:nelements() do V = V + d:volume(e) end
local Vx = 0.5 * 6 * n * R * R * math.sin(2 * math.pi / (6 * n)) * T
check(math.abs(V - Vx) < 1e-13, string.format("disc volume %.15g, 6n-gon %.15g", V, Vx))

local s = sprout.sheet { lx = 3, ly = 2, thickness = 0.25, nx = 6, ny = 4 }
check(s:nelements() == 48 and s:nvertices() == 70, "sheet counts")
V = 0
for e = 1, s:nelements() do V = V + s:volume(e) end
check(math.abs(V - 1.5) < 1e-14, "sheet volume " .. V)

-- the perturbation: same seed, same mesh; bounded by the amplitude
local a = sprout.disc { radius = R, thickness = T, resolution = n, perturb = 0.01, seed = 42 }
local b = sprout.disc { radius = R, thickness = T, resolution = n, perturb = 0.01, seed = 42 }
local c = sprout.disc { radius = R, thickness = T, resolution = n, perturb = 0.01, seed = 43 }
local same, differ, dmax = true, false, 0
for i = 1, a:nvertices() do
  local x, y, z = a:position(i)
  local x2, y2, z2 = b:position(i)
  local x3 = c:position(i)
  local x0, y0, z0 = d:position(i)
  same = same and x == x2 and y == y2 and z == z2
  differ = differ or x ~= x3
  dmax = math.max(dmax, math.abs(x - x0), math.abs(y - y0), math.abs(z - z0))
end
check(same, "the same seed gave different meshes")
check(differ, "different seeds gave the same mesh")
check(dmax <= 0.01 and dmax > 0.009, "perturbation " .. dmax)

-- uniform isotropic growth of the perturbed disc: a similarity
sprout.options { growth_mode = "exponential", dt = 0.2, tolerance = 1e-12 }
local k = 0.5
local X, Y, Z = a:initial_coords()
local KP, KP2, KR = a:field("KPAR"), a:field("KPAR2"), a:field("KPER")
for i = 1, #X do KP[i], KP2[i], KR[i] = k, k, k end
local c0 = a:shape().centroid
for step = 1, 3 do a:step(noop) end
local sc, err = math.exp(k * 0.6), 0
for i = 1, a:nvertices() do
  local p = { a:position(i) }
  local q = { X[i], Y[i], Z[i] }
  for j = 1, 3 do err = math.max(err, math.abs(p[j] - c0[j] - sc * (q[j] - c0[j])) / sc) end
end
print(string.format("perturbed disc, uniform growth: max |x - s x0| / s = %.3e", err))
check(err < 1e-9, "uniform growth error " .. err)

-- refinement is for tetrahedra only
sprout.options { refine = 1 }
local ok, msg = pcall(function() s:step(noop) end)
check(not ok and tostring(msg):find("only tetrahedral meshes can be refined", 1, true), "refine on P6: " .. tostring(msg))
sprout.options { refine = 0 }

for _, bad in ipairs {
  function() return sprout.disc { resolution = 0 } end,
  function() return sprout.disc { thickness = -1 } end,
  function() return sprout.sheet { nx = 0 } end,
  function() return sprout.disc { perturb = -0.1 } end,
  function() return sprout.disc { seed = -3 } end,
  function() return sprout.disc { perturb = 1, seed = 1 } end, -- inverts prisms
} do
  local ok2, m2 = pcall(bad)
  check(not ok2, "accepted a bad constructor call")
  print("refused: " .. tostring(m2))
end

if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
