-- bench/speed_accuracy.lua: error against time, sprout (linear and
-- exponential target strain) and CalculiX (ccx, C3D4 with the eigenstrain
-- as thermal expansion), on scenes with exact answers:
--  * fig06b / fig06c: first-step radial displacement rate of a unit sphere
--    against the exact solution for the step's eigenstrain (the exact solutions of docs/formulation-notes.md),
--    nu = 0 and 0.3, on sphere meshes of ~1k to ~100k vertices, each
--    written as .msh and read back by sprout (and converted for ccx);
--  * the fig12b/fig15 block: uniform growth along two linear polarisers,
--    extents after T against 2 e^{kT}, for a sweep of dt, both modes.
-- usage: build/sprout script bench/speed_accuracy.lua [OUTDIR [MAXRES [CCX_MAX_VERTICES]]]
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local out = arg and arg[1] or (src .. "/bench/results")
local maxres = tonumber(arg and arg[2]) or 23
-- ccx takes 8.5 minutes and 5 GB at 111k vertices here: a third argument
-- can cap the sizes it runs at (default: all)
local CCX_MAX = tonumber(arg and arg[3]) or math.huge
local svg = dofile(src .. "/bench/svg.lua")
os.execute("mkdir -p '" .. out .. "'")
local work = os.tmpname(); os.remove(work); os.execute("mkdir -p '" .. work .. "'")
local have_ccx = os.execute("command -v ccx >/dev/null 2>&1")
local have_time = os.execute("test -x /usr/bin/time")

local csv = assert(io.open(out .. "/speed_accuracy.csv", "w"))
-- memory: for sprout the elastic system's matrix + preconditioner (CHOLMOD's
-- peak use or the AMG hierarchy, m:stats().solver_mib); for the block the
-- process peak; for ccx the process's peak resident size (/usr/bin/time)
csv:write("scene,method,nu,g,vertices,elements,dt,steps,error,time_per_step_s,time_to_solution_s,mem_mib,note\n")
local function row(t)
  csv:write(string.format("%s,%s,%g,%s,%d,%d,%g,%d,%.6e,%.6g,%.6g,%.0f,%s\n", t.scene, t.method, t.nu or 0,
    t.g or "", t.nv, t.ne, t.dt, t.steps, t.err, t.tstep, t.tsol, t.mem or 0, t.note or ""))
  csv:flush()
  print(string.format("%-7s %-18s nu=%-3g %-7s %7d verts dt=%-5g err %.3e  step %.4f s  solution %.4f s  mem %.0f MiB %s",
    t.scene, t.method, t.nu or 0, t.g or "", t.nv, t.dt, t.err, t.tstep, t.tsol, t.mem or 0, t.note or ""))
end

----------------------------------------------------------------- fig06
local G = {
  ["r2"] = function(r) return r * r end,
  ["1-r2"] = function(r) return 1 - r * r end,
}

local exact = dofile(src .. "/bench/lib/sphere_exact.lua")
local exact_u, error_of, set_growth = exact.exact_u, exact.error_of, exact.set_growth

local function sprout_case(m, mode, nu, gname, dt, solver, note, pc)
  m:reset()
  sprout.options { dt = dt, poisson = nu, growth_mode = mode, solver = solver, steps = 1,
                   preconditioner = pc or "auto" }
  local g = G[gname]
  local t0 = sprout.clock()
  m:step(function(m) set_growth(m, g) end)
  local t = sprout.clock() - t0
  local u = {}
  for i = 1, m:nvertices() do u[i] = { m:displacement_rate(i) } end
  local h = mode == "linear" and g or function(r) return math.expm1 and math.expm1(g(r) * dt) / dt or (math.exp(g(r) * dt) - 1) / dt end
  local err = error_of(m, u, exact_u(h, nu))
  row { scene = gname == "r2" and "fig06b" or "fig06c", method = "sprout-" .. mode .. "-" .. (pc or "auto"), nu = nu, g = gname,
        nv = m:nvertices(), ne = m:nelements(), dt = dt, steps = 1, err = err, tstep = t, tsol = t,
        mem = m:stats().solver_mib, note = note }
  return err, t
end

-- CalculiX: the same mesh, the eigenstrain g dt as a nodal temperature with
-- expansion coefficient 1 (C3D4 interpolates it to its one integration
-- point: the element mean, as sprout does); 3-2-1 supports; SPOOLES.
local function ccx_case(m, nu, gname, dt)
  local g = G[gname]
  local base = work .. "/fig06"
  local f = assert(io.open(base .. ".inp", "w"))
  local n = m:nvertices()
  f:write("*NODE, NSET=Nall\n")
  local ia, ib, ic, best = 1, 1, 1, math.huge
  local bx, cy = -math.huge, -math.huge
  for i = 1, n do
    local x, y, z = m:initial_position(i)
    f:write(string.format("%d, %.12e, %.12e, %.12e\n", i, x, y, z))
    local r2 = x * x + y * y + z * z
    if r2 < best then best, ia = r2, i end
    if x > bx then bx, ib = x, i end
    if y > cy then cy, ic = y, i end
  end
  f:write("*ELEMENT, TYPE=C3D4, ELSET=Eall\n")
  for e = 1, m:nelements() do
    local a, b, c, d = m:element(e)
    f:write(string.format("%d, %d, %d, %d, %d\n", e, a, b, c, d))
  end
  f:write(string.format("*BOUNDARY\n%d, 1, 3, 0.\n%d, 2, 3, 0.\n%d, 3, 3, 0.\n", ia, ib, ic))
  f:write(string.format("*MATERIAL, NAME=M\n*ELASTIC\n1., %.12e\n*EXPANSION\n1.\n", nu))
  f:write("*SOLID SECTION, ELSET=Eall, MATERIAL=M\n*INITIAL CONDITIONS, TYPE=TEMPERATURE\nNall, 0.\n")
  f:write("*STEP\n*STATIC, SOLVER=SPOOLES\n*TEMPERATURE\n")
  for i = 1, n do
    local x, y, z = m:initial_position(i)
    f:write(string.format("%d, %.12e\n", i, g(math.sqrt(x * x + y * y + z * z)) * dt))
  end
  f:write("*NODE PRINT, NSET=Nall\nU\n*END STEP\n")
  f:close()
  local cmd = string.format("cd '%s' && %s ccx -i fig06 > ccx.log 2> ccx.time", work,
    have_time and "/usr/bin/time -f %M" or "")
  local t0 = sprout.clock()
  local ok = os.execute(cmd)
  local t = sprout.clock() - t0
  if not ok then print("ccx failed; see " .. work .. "/ccx.log"); return nil end
  local mem = 0
  local tf = io.open(work .. "/ccx.time")
  if tf then mem = (tonumber(tf:read("l") or "") or 0) / 1024; tf:close() end
  local u = {}
  for line in io.lines(base .. ".dat") do
    local i, a, b, c = line:match("^%s*(%d+)%s+(%S+)%s+(%S+)%s+(%S+)%s*$")
    if i then u[tonumber(i)] = { tonumber(a) / dt, tonumber(b) / dt, tonumber(c) / dt } end
  end
  for i = 1, n do if not u[i] then print("ccx: no displacement for node " .. i); return nil end end
  local err = error_of(m, u, exact_u(g, nu))
  row { scene = gname == "r2" and "fig06b" or "fig06c", method = "ccx", nu = nu, g = gname, nv = n,
        ne = m:nelements(), dt = dt, steps = 1, err = err, tstep = t, tsol = t, mem = mem,
        note = "wall time of the ccx process (read + solve + write)" }
  return err, t
end

local sizes = {}
for _, r in ipairs { 4, 6, 9, 13, 17, 23 } do if r <= maxres then sizes[#sizes + 1] = r end end
local dt06 = 0.01
local chart = { lin = {}, lina = {}, exp = {}, ccx = {} }
for _, res in ipairs(sizes) do
  local path = string.format("%s/sphere%d.msh", work, res)
  sprout.sphere { radius = 1, resolution = res }:write_msh(path)
  local m = sprout.load_msh(path) -- both methods read this same file
  collectgarbage()
  for _, nu in ipairs { 0.3, 0 } do
    -- fresh preconditioners (a Cholesky factor; an AMG hierarchy) for the
    -- charted cases, then the last one is reused for the others
    if nu == 0.3 then
      local e1, t1 = sprout_case(m, "linear", nu, "r2", dt06, "direct", "fresh Cholesky factor", "cholesky")
      chart.lin[#chart.lin + 1] = { t1, e1, label = tostring(m:nvertices()) }
    end
    local e4, t4 = sprout_case(m, "linear", nu, "r2", dt06, "direct", "fresh AMG hierarchy", "amg")
    local e2, t2 = sprout_case(m, "exponential", nu, "r2", dt06, "direct", "fresh AMG hierarchy", "amg")
    if nu == 0.3 then
      chart.lina[#chart.lina + 1] = { t4, e4 }
      chart.exp[#chart.exp + 1] = { t2, e2 }
    end
    for _, mode in ipairs { "linear", "exponential" } do
      sprout_case(m, mode, nu, "1-r2", dt06, "stale", "preconditioner of the same matrix reused", "amg")
    end
    if have_ccx and (nu == 0.3 or m:nvertices() < 30000) and m:nvertices() <= CCX_MAX then
      local e3, t3 = ccx_case(m, nu, "r2", dt06)
      if e3 and nu == 0.3 then chart.ccx[#chart.ccx + 1] = { t3, e3 } end
      if m:nvertices() < 30000 then ccx_case(m, nu, "1-r2", dt06) end
    end
  end
  os.remove(path)
end
svg.chart { path = out .. "/fig06b_error_vs_time.svg",
  title = "fig06b (rate r^2, nu = 0.3): first-step displacement error vs time",
  xlabel = "time to solution (s), one fresh solve", ylabel = "relative RMS error of u/dt",
  series = { { name = "sprout lin, Cholesky", points = chart.lin }, { name = "sprout lin, AMG", points = chart.lina },
             { name = "sprout exp, AMG", points = chart.exp, dashed = true }, { name = "CalculiX ccx", points = chart.ccx } } }

----------------------------------------------------------------- block
-- fig12b/fig15: uniform kpar, kpar2, kper along linear POL (x) and POL2 (y)
local K = { 1.0, 0.5, 0.2 }
local T = 1
local bchart = { linear = {}, exponential = {} }
for _, div in ipairs { 4, 8, 16 } do
  for _, mode in ipairs { "linear", "exponential" } do
    for _, dt in ipairs { 0.2, 0.1, 0.05, 0.02, 0.01 } do
      local m = sprout.cube { semidiameter = 1, divisions = div }
      local X, Y = m:initial_coords()
      local P, P2 = m:field("POL"), m:field("POL2")
      for i = 1, #X do P[i] = X[i]; P2[i] = Y[i] end
      m:growth(K[1], K[2], K[3])
      sprout.options { dt = dt, growth_mode = mode, poisson = 0.3, solver = "stale" }
      local nsteps = math.floor(T / dt + 0.5)
      local times = {}
      local t0 = sprout.clock()
      for s = 1, nsteps do
        local ts = sprout.clock()
        m:step()
        times[s] = sprout.clock() - ts
      end
      local tsol = sprout.clock() - t0
      table.sort(times)
      local lo, hi = { math.huge, math.huge, math.huge }, { -math.huge, -math.huge, -math.huge }
      for i = 1, m:nvertices() do
        local p = { m:position(i) }
        for k = 1, 3 do lo[k], hi[k] = math.min(lo[k], p[k]), math.max(hi[k], p[k]) end
      end
      local err = 0
      for k = 1, 3 do err = math.max(err, math.abs((hi[k] - lo[k]) / (2 * math.exp(K[k] * T)) - 1)) end
      row { scene = "block", method = "sprout-" .. mode, nu = 0.3, g = "uniform", nv = m:nvertices(),
            ne = m:nelements(), dt = dt, steps = nsteps, err = err, tstep = times[(#times + 1) // 2],
            tsol = tsol, mem = sprout.peak_memory() }
      if div == 8 then bchart[mode][#bchart[mode] + 1] = { tsol, math.max(err, 1e-16), label = "dt " .. dt } end
    end
  end
end
svg.chart { path = out .. "/block_error_vs_time.svg",
  title = "block (fig12b/fig15), 8^3 cells: extent error after T = 1 vs time",
  xlabel = "time to solution (s)", ylabel = "max relative extent error (floor 1e-16)",
  series = { { name = "sprout linear", points = bchart.linear }, { name = "sprout exponential", points = bchart.exponential, dashed = true } } }

csv:close()
os.execute("rm -rf '" .. work .. "'")
print("wrote " .. out .. "/speed_accuracy.csv, fig06b_error_vs_time.svg, block_error_vs_time.svg")
