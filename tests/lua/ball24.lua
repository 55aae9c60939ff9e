-- The 24-fold ball of fig13a kper and fig13b kper (models/meshes/README.md):
--   * both models carry the same ball24 block, and the ball it builds is the
--     one made here independently from models/meshes/ball24_sector.msh
--     (24 turned copies, vertices merged by position): the same vertices and
--     the same tetrahedra;
--   * the ball is closed and conforming: every surface vertex lies on the
--     unit sphere (a cut face left open would put interior vertices on the
--     surface) and the surface has 890 vertices;
--   * it is symmetric under a turn of 15 degrees about z (every vertex turned
--     is a vertex) and under no turn of 7.5 degrees;
--   * the models, loaded sandboxed, grow on it.
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local failures = 0
local function check(c, msg)
  if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end
  return c
end

local BEGIN, END = "-- BEGIN ball24 (models/meshes/sector_to_lua.py)\n", "-- END ball24\n"
local function block(path)
  local f = assert(io.open(path))
  local text = f:read("a")
  f:close()
  local b = text:find(BEGIN, 1, true)
  local e = text:find(END, 1, true)
  assert(b and e and e > b, path .. ": no ball24 block")
  return text:sub(b, e + #END - 1)
end

local MODELS = { "fig13a_kper", "fig13b_kper" }
local blocks = {}
for _, name in ipairs(MODELS) do blocks[#blocks + 1] = block(src .. "/models/" .. name .. ".lua") end
check(blocks[1] == blocks[2], "fig13a_kper.lua and fig13b_kper.lua carry different ball24 blocks")
local env = setmetatable({ sprout = sprout }, { __index = _G })
local ball24 = assert(load(blocks[1] .. "return ball24\n", "=ball24 block", "t", env))()
local m = ball24()

-- position keys: coordinates rounded to 1e-7 (the copies' shared vertices
-- agree to round-off, distinct vertices are far more than 1e-7 apart)
local function key(x, y, z)
  local function r(v) local q = math.floor(v * 1e7 + 0.5); return q == 0 and "0" or tostring(q) end
  return r(x) .. "," .. r(y) .. "," .. r(z)
end

-- the ball made here from the sector .msh
local S = sprout.load_msh(src .. "/models/meshes/ball24_sector.msh")
check(S:nvertices() == 222 and S:nelements() == 557,
  string.format("ball24_sector.msh: %d vertices, %d tets (expected 222, 557)", S:nvertices(), S:nelements()))
local N = 24
local ref, refkeys, nref = {}, {}, 0
local reftets = {}
for k = 0, N - 1 do
  local c, s = math.cos(2 * math.pi * k / N), math.sin(2 * math.pi * k / N)
  local ids = {}
  for i = 1, S:nvertices() do
    local x, y, z = S:initial_position(i)
    local kk = key(c * x - s * y, s * x + c * y, z)
    if not refkeys[kk] then nref = nref + 1; refkeys[kk] = nref end
    ids[i] = kk
  end
  for e = 1, S:nelements() do
    local t = { S:element(e) }
    for a = 1, 4 do t[a] = ids[t[a]] end
    table.sort(t)
    reftets[table.concat(t, " ")] = true
  end
end

local mkeys, nm = {}, 0
for i = 1, m:nvertices() do
  local kk = key(m:initial_position(i))
  if not mkeys[kk] then nm = nm + 1 end
  mkeys[kk] = i
end
print(string.format("ball24: %d vertices (%d distinct positions), %d tets; from the .msh: %d vertices",
  m:nvertices(), nm, m:nelements(), nref))
check(m:nvertices() == 2703 and nm == 2703 and nref == 2703,
  "the ball should have 2,703 distinct vertices, as the ball merged from the .msh")
check(m:nelements() == 557 * N, string.format("%d tets, expected %d", m:nelements(), 557 * N))
local missing = 0
for kk in pairs(refkeys) do if not mkeys[kk] then missing = missing + 1 end end
check(missing == 0, missing .. " vertices of the ball merged from the .msh are not in the model's ball")
local extra = 0
for e = 1, m:nelements() do
  local t = { m:element(e) }
  for a = 1, 4 do t[a] = key(m:initial_position(t[a])) end
  table.sort(t)
  if not reftets[table.concat(t, " ")] then extra = extra + 1 end
end
check(extra == 0, extra .. " tets of the model's ball are not in the ball merged from the .msh")

-- closed, on the unit sphere
local nsurf, worst = 0, 0
for i = 1, m:nvertices() do
  if m:on_surface(i) then
    nsurf = nsurf + 1
    local x, y, z = m:initial_position(i)
    worst = math.max(worst, math.abs(math.sqrt(x * x + y * y + z * z) - 1))
  end
end
local qmin = math.huge
for e = 1, m:nelements() do qmin = math.min(qmin, m:quality(e)) end
local vol = m:shape().volume
print(string.format("surface: %d vertices, max | |x| - 1 | %.2g; volume %.4f; min quality %.3f", nsurf, worst, vol, qmin))
check(nsurf == 890, nsurf .. " surface vertices, expected 890 (a cut face left open adds interior ones)")
check(worst < 1e-12, "a surface vertex is off the unit sphere by " .. worst)
check(math.abs(vol - 4.1593) < 1e-4, "volume " .. vol .. ", expected 4.1593")
check(qmin > 0.42, "min quality " .. qmin .. " (0.421 measured)")

-- symmetric under 15 degrees about z, not under 7.5
local function turned_found(deg)
  local a = math.rad(deg)
  local c, s, found = math.cos(a), math.sin(a), 0
  for i = 1, m:nvertices() do
    local x, y, z = m:initial_position(i)
    if mkeys[key(c * x - s * y, s * x + c * y, z)] then found = found + 1 end
  end
  return found
end
local f15, f75 = turned_found(15), turned_found(7.5)
print(string.format("turned by 15 degrees: %d of %d vertices land on a vertex; by 7.5: %d", f15, m:nvertices(), f75))
check(f15 == m:nvertices(), "not symmetric under a turn of 15 degrees about z")
check(f75 < m:nvertices() / 2, "symmetric under a turn of 7.5 degrees too: not the 24-fold ball")

-- the models, sandboxed, grow on it
for _, name in ipairs(MODELS) do
  local model = sprout.load_model(src .. "/models/" .. name .. ".lua")
  local mm = model.mesh
  check(mm:nvertices() == 2703 and mm:nelements() == 13368,
    string.format("%s: mesh %d vertices, %d tets (expected the ball: 2,703, 13,368)", name, mm:nvertices(), mm:nelements()))
end

if failures > 0 then error(failures .. " check(s) failed") end
print("ball24: all checks passed")
