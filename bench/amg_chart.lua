-- bench/amg_chart.lua: the AMG comparison (amg_compare.sh) on the
-- speed/accuracy chart of bench/README.md section 2. The three
-- preconditioners solve the same matrices to the same tolerance, so they
-- share each mesh's discretisation error: this script measures that error
-- once per sphere resolution in the comparison's CSVs (the first step of
-- the fig06b rule, linear mode, dt 0.1, nu 0.3, against the exact answer,
-- as speed_accuracy.lua measures it), with the assembly time of that
-- step, and charts error against assembly + setup + solve for sprout's
-- AMG, GAMG and BoomerAMG (one rank, nu = 0.3) beside the section-2
-- series (sprout Cholesky, sprout AMG, CalculiX) from
-- bench/results/speed_accuracy.csv.
-- Run it with one thread, as the comparison ran:
--   OMP_NUM_THREADS=1 build/sprout script bench/amg_chart.lua OUTDIR CSV...
-- Writes OUTDIR/amg_error.csv and OUTDIR/amg_error_vs_time.svg.
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local out = arg[1] or (src .. "/bench/results")
local csvs = {}
for k = 2, #arg do csvs[#csvs + 1] = arg[k] end
if #csvs == 0 then csvs = { out .. "/amg_compare.csv" } end
local svg = dofile(src .. "/bench/svg.lua")
os.execute("mkdir -p '" .. out .. "'")
local exact = dofile(src .. "/bench/lib/sphere_exact.lua")

local function rows(path)
  local t, head = {}, nil
  for line in io.lines(path) do
    local f = {}
    for v in (line .. ","):gmatch("([^,]*),") do f[#f + 1] = v end
    if not head then head = f else
      local r = {}
      for i, h in ipairs(head) do r[h] = tonumber(f[i]) or f[i] end
      t[#t + 1] = r
    end
  end
  return t
end

-- the comparison's rows at nu = 0.3 on one rank, by method and resolution
local cmp, resolutions, seen = {}, {}, {}
for _, path in ipairs(csvs) do
  for _, r in ipairs(rows(path)) do
    if r.ranks == 1 and math.abs(r.nu - 0.3) < 1e-9 then
      cmp[#cmp + 1] = r
      if not seen[r.resolution] then seen[r.resolution] = true; resolutions[#resolutions + 1] = r.resolution end
    end
  end
end
table.sort(resolutions)

-- each mesh's error and assembly time (sprout's AMG; any of the three
-- reaches the same answer to the tolerance 1e-8)
-- (kept in OUTDIR/amg_error.csv: a resolution already there is not run
-- again; delete the file to measure afresh)
local err, asm, nverts = {}, {}, {}
local epath = out .. "/amg_error.csv"
if io.open(epath) then
  for _, r in ipairs(rows(epath)) do err[r.resolution], asm[r.resolution], nverts[r.resolution] = r.error, r.assembly_s, r.vertices end
end
sprout.options { dt = 0.1, poisson = 0.3, solver = "stale", preconditioner = "amg", growth_mode = "linear" }
local g = function(r) return r * r end
for _, res in ipairs(resolutions) do
  if err[res] then goto next end
  local m = sprout.sphere { radius = 1, resolution = res }
  m:step(function(m) exact.set_growth(m, g) end)
  local u = {}
  for i = 1, m:nvertices() do u[i] = { m:displacement_rate(i) } end
  err[res] = exact.error_of(m, u, exact.exact_u(g, 0.3))
  asm[res], nverts[res] = m:stats().t_assembly, m:nvertices()
  print(string.format("resolution %d: %d vertices, error %.4e, assembly %.3f s", res, nverts[res], err[res], asm[res]))
  m, u = nil, nil
  collectgarbage()
  ::next::
end
local ef = assert(io.open(epath, "w"))
ef:write("resolution,vertices,error,assembly_s\n")
local all = {}
for res in pairs(err) do all[#all + 1] = res end
table.sort(all)
for _, res in ipairs(all) do ef:write(string.format("%d,%d,%.6e,%.4f\n", res, nverts[res], err[res], asm[res])) end
ef:close()

local series = {}
local function add(name, pts, dashed)
  table.sort(pts, function(a, b) return a[1] < b[1] end)
  if #pts > 0 then series[#series + 1] = { name = name, points = pts, dashed = dashed } end
end
local sa = src .. "/bench/results/speed_accuracy.csv"
if io.open(sa) then
  local by = { ["sprout-linear-cholesky"] = {}, ["sprout-linear-amg"] = {}, ccx = {} }
  for _, r in ipairs(rows(sa)) do
    if r.scene == "fig06b" and math.abs(r.nu - 0.3) < 1e-9 and by[r.method] then
      local p = by[r.method]
      p[#p + 1] = { r.time_to_solution_s, r.error }
    end
  end
  add("sprout Cholesky (sec. 2)", by["sprout-linear-cholesky"])
  add("sprout AMG (sec. 2)", by["sprout-linear-amg"])
  add("CalculiX (sec. 2)", by.ccx)
end
local names = { sprout = "sprout AMG (sec. 7)", gamg = "GAMG (sec. 7)", hypre = "BoomerAMG (sec. 7)" }
for _, m in ipairs { "sprout", "gamg", "hypre" } do
  local pts = {}
  for _, r in ipairs(cmp) do
    if r.method == m then pts[#pts + 1] = { asm[r.resolution] + r.setup_s + r.solve_s, err[r.resolution] } end
  end
  add(names[m], pts, true)
end
svg.chart { path = out .. "/amg_error_vs_time.svg",
  title = "fig06b (rate r^2, nu = 0.3): first-step error vs time, one thread",
  xlabel = "time (s): assembly + preconditioner setup + CG, one fresh solve",
  ylabel = "relative RMS error of u/dt", series = series }
print("wrote " .. out .. "/amg_error.csv, amg_error_vs_time.svg")
