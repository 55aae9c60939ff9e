-- fig08 and fig09a-b: isotropic growth of a cube, run in full.
--   fig08: the corners protrude and vorticity is non-zero, where the
--          sphere with radial growth (fig06b) has essentially none;
--   fig09a-b: residual strain clearly non-zero, vorticity non-zero, the
--          fast-growing side larger.
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end

local function max_norm(m, name)
  local mx = 0
  for e = 1, m:nelements() do
    local v, s = { m:output(name, e) }, 0
    for k = 1, #v do s = s + v[k] * v[k] end
    mx = math.max(mx, math.sqrt(s))
  end
  return mx
end

local function run(name)
  local dir = os.tmpname(); os.remove(dir)
  local model = sprout.run_model(src .. "/models/" .. name .. ".lua", { outdir = dir, quiet = true })
  os.execute("rm -rf '" .. dir .. "'")
  return model.mesh
end

-- volume-weighted RMS of |vorticity| relative to that of the isotropic
-- specified growth rate g (|G| = sqrt 3 g): element maxima are dominated by
-- discretisation noise, the RMS by the field
local function rel_vorticity(m)
  local sw, sg, V = 0, 0, 0
  for e = 1, m:nelements() do
    local v = m:volume(e)
    local w = { m:output("vorticity", e) }
    local g = m:output("specified_growth", e)
    sw = sw + v * (w[1] ^ 2 + w[2] ^ 2 + w[3] ^ 2)
    sg = sg + v * g * g
    V = V + v
  end
  return math.sqrt(sw / V) / math.sqrt(sg / V)
end

-- fig08
local cube = run("fig08_cube_corners")
local c = cube:shape().centroid
local corner, face = 0, 0
for i = 1, cube:nvertices() do
  local x0, y0, z0 = cube:initial_position(i)
  local x, y, z = cube:position(i)
  local d = math.sqrt((x - c[1]) ^ 2 + (y - c[2]) ^ 2 + (z - c[3]) ^ 2)
  if math.abs(math.abs(x0) - 1) < 1e-12 and math.abs(math.abs(y0) - 1) < 1e-12 and math.abs(math.abs(z0) - 1) < 1e-12 then
    corner = math.max(corner, d)
  elseif math.abs(math.abs(x0) - 1) < 1e-12 and math.abs(y0) < 1e-12 and math.abs(z0) < 1e-12 then
    face = math.max(face, d)
  end
end
local wc = rel_vorticity(cube)
-- the sphere with radial growth, one step (fig06b's rule)
sprout.options { dt = 0.1, poisson = 0.3, steps = 0, stop = 1 }
local sphere = sprout.sphere { radius = 1, resolution = 6 }
sphere:step(function(m)
  local X, Y, Z = m:initial_coords()
  m:growth(function(i) return X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2 end, function(i) return X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2 end,
           function(i) return X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2 end)
end)
local ws = rel_vorticity(sphere)
print(string.format("fig08: corner/face-centre distance %.3f (initially %.3f); RMS |vorticity| / RMS rate: cube %.3e, sphere %.3e",
  corner / face, math.sqrt(3), wc, ws))
check(corner / face > math.sqrt(3) * 1.3, "fig08: the corners do not protrude")
check(wc > 0.02, "fig08: vorticity should be clearly non-zero")
check(wc > 10 * ws, "fig08: the cube should rotate far more than the sphere (whose vorticity is discretisation noise)")

-- fig09a-b
local g9 = run("fig09a_cube_linear_gradient")
local lo, hi = { math.huge, -math.huge }, { math.huge, -math.huge }
for i = 1, g9:nvertices() do
  local x0 = g9:initial_position(i)
  local _, y = g9:position(i)
  if math.abs(x0 + 1) < 1e-12 then lo = { math.min(lo[1], y), math.max(lo[2], y) } end
  if math.abs(x0 - 1) < 1e-12 then hi = { math.min(hi[1], y), math.max(hi[2], y) } end
end
local ratio = (hi[2] - hi[1]) / (lo[2] - lo[1])
local rr = max_norm(g9, "residual_strain_rate") / max_norm(g9, "specified_growth")
local w9 = rel_vorticity(g9)
print(string.format("fig09a-b: right/left face height %.3f; max |residual rate| / max |G| %.3f; RMS |vorticity| / RMS rate %.3f",
  ratio, rr, w9))
check(ratio > 3, "fig09: the fast side should be much larger")
check(rr > 0.05, "fig09: residual strain should be clearly non-zero")
check(w9 > 0.02, "fig09: vorticity should be non-zero")
if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
