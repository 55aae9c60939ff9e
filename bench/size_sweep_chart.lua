-- bench/size_sweep_chart.lua: the table and charts of the size sweep from
-- the lines bench/size_sweep.lua printed (bench/size_sweep.sh runs both).
-- A third argument, the same sweep with element_outputs = none, adds its
-- peak memory to the memory chart and a column to the table; a fourth, the
-- sweep with matrix_storage = symmetric, its stale step to the time chart
-- and its peak memory to the memory chart, and two columns.
-- usage: build/sprout script bench/size_sweep_chart.lua SWEEP.txt OUTDIR [SWEEP_NONE.txt [SWEEP_SYMMETRIC.txt]]
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local svg = dofile(src .. "/bench/svg.lua")
local inp, out, inp_none, inp_sym = arg[1], arg[2] or (src .. "/bench/results"), arg[3], arg[4]
if inp_none == "" then inp_none = nil end
local function read(path)
  local rows = {}
  for line in io.lines(path) do
    local r = {}
    for k, v in line:gmatch("(%S+) (%S+)") do r[k] = tonumber(v) or v end
    if r.vertices then rows[#rows + 1] = r end
  end
  table.sort(rows, function(a, b) return a.vertices < b.vertices end)
  assert(#rows > 0, "no sweep lines in " .. path)
  return rows
end
local rows = read(inp)
local none = {}
if inp_none then for _, r in ipairs(read(inp_none)) do none[r.vertices] = r end end
local sym = {}
if inp_sym then for _, r in ipairs(read(inp_sym)) do sym[r.vertices] = r end end
local csv = assert(io.open(out .. "/size_sweep.csv", "w"))
csv:write("resolution,vertices,elements,threads,first_step_s,first_setup_s,stale_step_s,assembly_s,solve_s,iterations,solver_mib,vtu_s,peak_rss_mib,peak_rss_none_mib,stale_step_symmetric_s,peak_rss_symmetric_mib\n")
-- the median CG iterations of the stale steps (all but the first)
local function stale_its(r)
  local t = {}
  for v in tostring(r.iterations):gmatch("[^,]+") do t[#t + 1] = tonumber(v) end
  table.remove(t, 1)
  table.sort(t)
  return #t > 0 and t[(#t + 1) // 2] or 0
end
for _, r in ipairs(rows) do r.stale_its = stale_its(r); r.per_it = r.stale_its > 0 and r.solve_s / r.stale_its or 0 end
print(string.format("| vertices | tetrahedra | first step | stale step (median) | assembly | solve | CG its (median) | solve per it | s per 10^6 vertices | peak RSS | bytes per vertex | peak RSS, element_outputs = none | bytes per vertex | stale step, matrix_storage = symmetric | peak RSS, symmetric |"))
print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for _, r in ipairs(rows) do
  local n, y = none[r.vertices], sym[r.vertices]
  csv:write(string.format("%d,%d,%d,%d,%.3f,%.3f,%.4f,%.4f,%.4f,%s,%.1f,%.3f,%.1f,%s,%s,%s\n", r.resolution, r.vertices,
    r.elements, r.threads, r.first_s, r.first_setup_s, r.total_s, r.assembly_s, r.solve_s,
    '"' .. r.iterations .. '"', r.solver_mib, r.vtu_s, r.rss_steps_mib,
    n and string.format("%.1f", n.rss_steps_mib) or "", y and string.format("%.4f", y.total_s) or "",
    y and string.format("%.1f", y.rss_steps_mib) or ""))
  print(string.format("| %d | %d | %.2f s | %.3f s | %.3f s | %.3f s | %d | %.4f s | %.2f s | %.0f MiB | %.0f | %s | %s | %s | %s |", r.vertices,
    r.elements, r.first_s, r.total_s, r.assembly_s, r.solve_s, r.stale_its, r.per_it,
    r.total_s / r.vertices * 1e6, r.rss_steps_mib,
    r.rss_steps_mib * 1048576 / r.vertices,
    n and string.format("%.0f MiB", n.rss_steps_mib) or "",
    n and string.format("%.0f", n.rss_steps_mib * 1048576 / r.vertices) or "",
    y and string.format("%.3f s", y.total_s) or "", y and string.format("%.0f MiB", y.rss_steps_mib) or ""))
end
csv:close()
-- the ideal linear lines through the largest size
local big = rows[#rows]
local function ideal(key)
  local a = rows[1].vertices
  return { { a, big[key] * a / big.vertices }, { big.vertices, big[key] } }
end
local function series(key, lab)
  local pts = {}
  for _, r in ipairs(rows) do pts[#pts + 1] = { r.vertices, r[key] } end
  return { name = lab, points = pts }
end
-- a variant sweep's values of key at the sizes both sweeps ran
local function variant_points(by_vertices, key)
  local pts = {}
  for _, r in ipairs(rows) do
    local v = by_vertices[r.vertices]
    if v then pts[#pts + 1] = { r.vertices, v[key] } end
  end
  return pts
end
local s_ideal = ideal("total_s"); local f_ideal = ideal("first_s")
svg.chart { path = out .. "/size_sweep_time.svg", title = "fig06b sphere: seconds per step against vertices",
  xlabel = "vertices", ylabel = "seconds",
  series = (function()
    local t = { series("first_s", "first step (AMG setup)"), series("total_s", "stale-AMG step (median)"),
      { name = "linear (first)", points = f_ideal, dashed = true },
      { name = "linear (stale)", points = s_ideal, dashed = true } }
    if inp_sym then
      table.insert(t, 3, { name = "stale, symmetric", points = variant_points(sym, "total_s") })
    end
    return t
  end)() }
local m_ideal = ideal("rss_steps_mib")
svg.chart { path = out .. "/size_sweep_memory.svg", title = "fig06b sphere: peak resident memory against vertices",
  xlabel = "vertices", ylabel = "MiB",
  series = (function()
    local t = { series("rss_steps_mib", "peak RSS"), series("solver_mib", "matrix + AMG hierarchy"),
      { name = "linear", points = m_ideal, dashed = true } }
    if inp_none then
      table.insert(t, 2, { name = "peak RSS, outputs none", points = variant_points(none, "rss_steps_mib") })
    end
    if inp_sym then
      table.insert(t, 2, { name = "peak RSS, symmetric", points = variant_points(sym, "rss_steps_mib") })
    end
    if inp_none or inp_sym then
      t[#t + 1] = { name = "4 GiB", points = { { rows[1].vertices, 4096 }, { big.vertices, 4096 } }, dashed = true }
    end
    return t
  end)() }
-- ratios between the two largest decades
local function near(n)
  local best
  for _, r in ipairs(rows) do
    if not best or math.abs(math.log(r.vertices / n)) < math.abs(math.log(best.vertices / n)) then best = r end
  end
  return best
end
local a, b = near(85000), big
if a ~= b then
  print(string.format("from %d to %d vertices (x%.2f): stale step x%.2f, solve per CG iteration x%.2f, first step x%.2f, peak RSS x%.2f",
    a.vertices, b.vertices, b.vertices / a.vertices, b.total_s / a.total_s,
    a.per_it > 0 and b.per_it / a.per_it or 0, b.first_s / a.first_s, b.rss_steps_mib / a.rss_steps_mib))
end
print("wrote " .. out .. "/size_sweep.csv, size_sweep_time.svg, size_sweep_memory.svg")
