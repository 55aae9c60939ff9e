-- bench/failure_modes.lua: where the method fails, and how sprout behaves
-- there (the known failure modes (bench/README.md)). Four sweeps, each an error curve plus what
-- happens at the failure point:
--  1. time step: fig06b grown to T = 1 with dt from 0.01 to 1 (growth per
--     step up to 100%), linear and exponential modes, against a dt = 0.0025
--     reference; past max_step_growth (0.5) steps are refused, and with the
--     guard lifted we find where elements invert;
--  2. Poisson's ratio 0.3 -> 0.4999: first-step error of fig06b against the
--     exact solution (locking of linear tetrahedra), and CG iterations;
--  3. flat elements: a sphere mesh squashed by s in z (aspect ratio 1/s),
--     uniform growth (exact answer: a similarity): error and solver effort;
--  4. incompatible growth (fig08's corner growth on a cube) with a rising
--     rate until an element would invert: the refusal message.
-- usage: build/sprout script bench/failure_modes.lua [OUTDIR]
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local out = arg and arg[1] or (src .. "/bench/results")
local svg = dofile(src .. "/bench/svg.lua")
os.execute("mkdir -p '" .. out .. "'")
local csv = assert(io.open(out .. "/failure_modes.csv", "w"))
csv:write("sweep,method,parameter,value,error,iterations,min_quality,outcome\n")
local function row(sweep, method, param, value, err, its, q, outcome)
  csv:write(string.format("%s,%s,%s,%g,%.6e,%d,%.4f,\"%s\"\n", sweep, method, param, value, err or -1, its or 0, q or -1, outcome or "ok"))
  csv:flush()
  print(string.format("%-9s %-12s %s=%-8g err %-10s its %-4d qmin %-7s %s", sweep, method, param, value,
    err and string.format("%.3e", err) or "-", its or 0, q and string.format("%.4f", q) or "-", outcome or "ok"))
end

local function r2_rule(m)
  local X, Y, Z = m:initial_coords()
  local KP, KP2, KR = m:field("KPAR"), m:field("KPAR2"), m:field("KPER")
  for i = 1, #X do local g = X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2; KP[i], KP2[i], KR[i] = g, g, g end
end

local function qmin(m)
  local q = 1
  for e = 1, m:nelements() do q = math.min(q, m:quality(e)) end
  return q
end

local function positions(m)
  local p = {}
  for i = 1, m:nvertices() do p[i] = { m:position(i) } end
  return p
end

-- RMS distance between two position sets, relative to the body's size
local function rms_diff(a, b)
  local s, size = 0, 0
  for i = 1, #a do
    for k = 1, 3 do s = s + (a[i][k] - b[i][k]) ^ 2; size = math.max(size, math.abs(b[i][k])) end
  end
  return math.sqrt(s / #a) / size
end

----------------------------------------------------------- 1. time step
local mesh = sprout.sphere { radius = 1, resolution = 5 }
local function grow(mode, dt, guard)
  mesh:reset()
  sprout.options { dt = dt, growth_mode = mode, poisson = 0.3, max_step_growth = guard, solver = "stale" }
  local n = math.floor(1 / dt + 0.5)
  local its = 0
  for s = 1, n do
    local ok, err = pcall(mesh.step, mesh, r2_rule)
    if not ok then return nil, its, tostring(err) end
    its = math.max(its, mesh:stats().iterations)
  end
  return positions(mesh), its
end
local ref = grow("exponential", 0.0025, 0.5)
local dtc = { linear = {}, exponential = {} }
for _, mode in ipairs { "linear", "exponential" } do
  for _, dt in ipairs { 0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5, 1.0 } do -- each divides T = 1
    local p, its, msg = grow(mode, dt, 0.5)
    if p then
      local e = rms_diff(p, ref)
      row("dt", mode, "dt", dt, e, its, qmin(mesh))
      dtc[mode][#dtc[mode] + 1] = { dt, e }
    else
      row("dt", mode, "dt", dt, nil, its, nil, msg:gsub('"', "'"))
      -- lift the guard: does the step then invert elements?
      local p2, its2, msg2 = grow(mode, dt, 100)
      if p2 then
        row("dt", mode .. "-noguard", "dt", dt, rms_diff(p2, ref), its2, qmin(mesh))
      else
        row("dt", mode .. "-noguard", "dt", dt, nil, its2, nil, msg2:gsub('"', "'"))
      end
    end
  end
end
svg.chart { path = out .. "/dt_sweep.svg", title = "fig06b to T = 1: error vs dt (reference dt = 0.0025)",
  xlabel = "dt (max growth per step = dt)", ylabel = "RMS position error / size",
  series = { { name = "linear", points = dtc.linear }, { name = "exponential", points = dtc.exponential, dashed = true } } }

------------------------------------------------------ 2. Poisson's ratio
local function exact06b(nu)
  return function(r)
    if r == 0 then return 0 end
    return (1 + nu) / (1 - nu) * (r ^ 5 / 5) / (r * r) + 2 * (1 - 2 * nu) / (1 - nu) * 0.2 * r
  end
end
local function first_step_error(m, nu)
  m:reset()
  sprout.options { dt = 0.01, growth_mode = "linear", poisson = nu, max_step_growth = 0.5, solver = "direct" }
  m:step(r2_rule)
  local uex = exact06b(nu)
  local n, dx, dy, dz = m:nvertices(), 0, 0, 0
  local u = {}
  for i = 1, n do
    local x, y, z = m:initial_position(i)
    local r = math.sqrt(x * x + y * y + z * z)
    local a, b, c = m:displacement_rate(i)
    local s = r > 0 and uex(r) / r or 0
    u[i] = { a - s * x, b - s * y, c - s * z, r }
    dx, dy, dz = dx + u[i][1] / n, dy + u[i][2] / n, dz + u[i][3] / n
  end
  local se, umax = 0, 0
  for i = 1, n do
    se = se + (u[i][1] - dx) ^ 2 + (u[i][2] - dy) ^ 2 + (u[i][3] - dz) ^ 2
    umax = math.max(umax, math.abs(uex(u[i][4])))
  end
  return math.sqrt(se / n) / umax, m:stats().iterations
end
local nuc = {}
for _, res in ipairs { 5, 9 } do
  local m = sprout.sphere { radius = 1, resolution = res }
  nuc[res] = {}
  for _, nu in ipairs { 0.3, 0.4, 0.45, 0.49, 0.495, 0.499, 0.4999 } do
    local ok, e, its = pcall(first_step_error, m, nu)
    if ok then
      row("poisson", "res" .. res, "nu", nu, e, its)
      nuc[res][#nuc[res] + 1] = { 0.5 - nu, e }
    else
      row("poisson", "res" .. res, "nu", nu, nil, 0, nil, tostring(e):gsub('"', "'"))
    end
  end
end
svg.chart { path = out .. "/poisson_sweep.svg", title = "fig06b first step: error vs 0.5 - nu (locking)",
  xlabel = "0.5 - nu", ylabel = "relative RMS error of u/dt",
  series = { { name = "1.5k vertices", points = nuc[5] }, { name = "7.7k vertices", points = nuc[9] } } }

---------------------------------------------------------- 3. flat elements
local base = sprout.sphere { radius = 1, resolution = 5 }
local flc = {}
for _, s in ipairs { 1, 0.3, 0.1, 0.03, 0.01, 0.003, 0.001, 1e-4 } do
  local xyz, tets = {}, {}
  for i = 1, base:nvertices() do
    local x, y, z = base:initial_position(i)
    xyz[#xyz + 1] = x; xyz[#xyz + 1] = y; xyz[#xyz + 1] = z * s
  end
  for e = 1, base:nelements() do
    local a, b, c, d = base:element(e)
    tets[#tets + 1] = a; tets[#tets + 1] = b; tets[#tets + 1] = c; tets[#tets + 1] = d
  end
  local m = sprout.mesh_from_arrays(xyz, tets)
  local q0 = qmin(m)
  sprout.options { dt = 0.1, growth_mode = "exponential", poisson = 0.3, max_step_growth = 0.5, solver = "direct" }
  local ok, err = pcall(m.step, m, function(m) m:growth(1, 1, 1) end)
  if ok then
    -- exact: a similarity by e^{0.1}
    local k = math.exp(0.1)
    local e, size = 0, 0
    local c0 = { 0, 0, 0 }
    for i = 1, m:nvertices() do
      local p = { m:initial_position(i) }
      for j = 1, 3 do c0[j] = c0[j] + p[j] end
    end
    -- compare shapes up to translation: centre both on their vertex means
    local cm = { 0, 0, 0 }
    for i = 1, m:nvertices() do
      local p = { m:position(i) }
      for j = 1, 3 do cm[j] = cm[j] + p[j] end
    end
    for i = 1, m:nvertices() do
      local p, p0 = { m:position(i) }, { m:initial_position(i) }
      for j = 1, 3 do
        local d = (p[j] - cm[j] / m:nvertices()) - k * (p0[j] - c0[j] / m:nvertices())
        e = math.max(e, math.abs(d)); size = math.max(size, math.abs(p0[j]))
      end
    end
    local st = m:stats()
    row("flat", "sphere", "aspect", 1 / s, e / size, st.iterations, q0,
      string.format("residual %.2e", st.residual))
    flc[#flc + 1] = { 1 / s, math.max(e / size, 1e-17) }
  else
    row("flat", "sphere", "aspect", 1 / s, nil, 0, q0, tostring(err):gsub('"', "'"))
  end
end
svg.chart { path = out .. "/flat_sweep.svg", title = "uniform growth of a squashed sphere: error vs aspect ratio",
  xlabel = "aspect ratio 1/s", ylabel = "max position error / size (exact: similarity)",
  series = { { name = "sprout, direct", points = flc } } }

------------------------------------------ 4. incompatible growth, inversion
local cube = sprout.cube { semidiameter = 1, divisions = 6 }
for _, kmax in ipairs { 1, 2, 4, 8, 16, 32 } do
  cube:reset()
  sprout.options { dt = 0.1, growth_mode = "linear", poisson = 0.3, max_step_growth = 100, solver = "stale" }
  local rule = function(m)
    local X, Y, Z = m:initial_coords()
    local K = { m:field("KPAR"), m:field("KPAR2"), m:field("KPER") }
    for i = 1, #X do
      local r = math.sqrt(X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2)
      local g = r <= 1 and 0 or kmax * (r - 1) / (math.sqrt(3) - 1)
      for k = 1, 3 do K[k][i] = g end
    end
  end
  local outcome, steps = "ok", 0
  for s = 1, 10 do
    local ok, err = pcall(cube.step, cube, rule)
    if not ok then outcome = tostring(err):gsub('"', "'"); break end
    steps = s
  end
  row("invert", "cube6", "kmax_dt", kmax * 0.1, nil, steps, qmin(cube), outcome)
end

csv:close()
print("wrote " .. out .. "/failure_modes.csv and dt_sweep.svg, poisson_sweep.svg, flat_sweep.svg")
