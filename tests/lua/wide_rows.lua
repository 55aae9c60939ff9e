-- A vertex with more than 256 neighbours (the hub of a fan of 300 prisms):
-- the element -> block map then needs two bytes per place, not one. Uniform
-- isotropic growth of such a mesh is a similarity (exact: every length
-- times exp(k dt), no residual strain), on both block maps' paths (this
-- mesh's, and the disc's, whose rows are short), with full and symmetric
-- storage.
local failures = 0
local function check(c, msg)
  if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end
end
-- a fan of N triangles around the origin (vertex 1) in the unit disc
local function fan(N)
  local xyz, tri = { 0, 0, 0 }, {}
  for k = 0, N - 1 do
    local a = 2 * math.pi * k / N
    xyz[#xyz + 1], xyz[#xyz + 2], xyz[#xyz + 3] = math.cos(a), math.sin(a), 0
    tri[#tri + 1], tri[#tri + 2], tri[#tri + 3] = 1, 2 + k, 2 + (k + 1) % N
  end
  return xyz, tri
end
local xyz, tri = fan(300)
local k, dt = 0.2, 0.1
for _, storage in ipairs { "full", "symmetric" } do
  for _, make in ipairs {
    function() return sprout.extrude { xyz = xyz, triangles = tri, thickness = 0.1 } end,
    function() return sprout.disc { radius = 1, thickness = 0.1, resolution = 4 } end } do
    sprout.options { dt = dt, poisson = 0.3, growth_mode = "exponential", matrix_storage = storage }
    local m = make()
    local v0 = m:shape().volume
    m:step(function(m) m:growth(k, k, k) end)
    local ratio = m:shape().volume / v0
    local want = math.exp(3 * k * dt)
    local rs = m:stats().max_residual_strain_rate
    print(string.format("%-9s %d prisms: volume ratio %.15f (exact %.15f), max residual strain rate %.2e",
      storage, m:nelements(), ratio, want, rs))
    check(math.abs(ratio - want) < 1e-10, storage .. ": not a similarity")
    check(rs < 1e-10, storage .. ": residual strain " .. rs)
  end
end
sprout.options { matrix_storage = "full", growth_mode = "exponential" }

-- A hub past the row limit (65535 blocks, the element -> block map's two
-- bytes): 33,000 prisms, whose hub vertices have 66,002 neighbours each.
-- The step is refused, naming the lowest such vertex and its count.
local W = 33000
local wx, wt = fan(W)
local wide = sprout.extrude { xyz = wx, triangles = wt, thickness = 0.1 }
local ok, err = pcall(function() wide:step(function(m) m:growth(0.2, 0.2, 0.2) end) end)
print("hub of " .. W .. " prisms: " .. tostring(err))
check(not ok and tostring(err):find("vertex 0 has 66002 neighbours %(itself included%), more " ..
  "than the 65535 a matrix row may have"), "the wide row was not refused as such: " .. tostring(err))
check(wide:nvertices() == 2 * (W + 1), "the refused step changed the mesh")
if failures > 0 then error(failures .. " check(s) failed") end
