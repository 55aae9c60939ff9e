-- The unrefined scenes (docs/scenes.md: fig10, fig12, fig15; fig13 and
-- fig16e-g now run with refinement and are checked by refined_scenes.lua):
-- every model is run in full (sprout.run_model) and its final form is
-- checked by number against what the figure shows.
--   Exact scenes (fig12b, fig12c, fig15: uniform growth along linear
--   polarisers): residual strain rate <= 1e-6 of the specified rate (the
--   solves stop at relative residual 1e-8; measured 1e-7) and the
--   block's edges = 2 e^{kT} to 1e-6 relative (bounding box of positions:
--   a cube's inertia is isotropic, so m:shape() axes would be arbitrary).
--   The other scenes: the qualitative form, with the margins stated below.
-- Every model must also end with good elements (min quality >= 0.1): these
-- scenes run on the unrefined mesh, grown only as far as it allows.
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local geom = dofile(src .. "/tests/lua/lib/geometry.lua")
local bbox, width, qmin, nearest_initial, rel = geom.bbox, geom.width, geom.qmin, geom.nearest_initial, geom.rel
local failures = 0
local function check(c, msg)
  if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end
  return c
end

local T_SETUP = 2.0 -- the set-up phase of every polariser scene (growth off, POL diffuses)




-- largest |component| of the residual strain rate over all elements (last step)
local function max_residual(m)
  local r = 0
  for e = 1, m:nelements() do
    local R = { m:output("residual_strain_rate", e) }
    for k = 1, 9 do r = math.max(r, math.abs(R[k])) end
  end
  return r
end


local times, total = {}, 0
local function run(name)
  local dir = os.tmpname(); os.remove(dir)
  local t0 = sprout.clock()
  local model = sprout.run_model(src .. "/models/" .. name .. ".lua", { outdir = dir, quiet = true })
  local dt = sprout.clock() - t0
  os.execute("rm -rf '" .. dir .. "'")
  local m = model.mesh
  local q = qmin(m)
  total = total + dt
  times[#times + 1] = string.format("%-34s %5d vertices %3d steps %6.2f s  qmin %.3f", name, m:nvertices(),
    m:stepnum(), dt, q)
  check(q >= 0.1, name .. ": min element quality " .. q .. " < 0.1")
  return m
end


-- fig12b, fig12c, fig15: exact blocks. Growth for T = t_end - T_SETUP.
local function exact_block(name, kx, ky, kz)
  local m = run(name)
  local T = m:time() - T_SETUP
  local b = bbox(m)
  local ex = { 2 * math.exp(kx * T), 2 * math.exp(ky * T), 2 * math.exp(kz * T) }
  local kmax = math.max(kx, ky, kz)
  local r1, r2 = max_residual(m), m:stats().max_residual_strain_rate
  print(string.format("%s: T = %.2f, box %.6f x %.6f x %.6f (exact %.6f x %.6f x %.6f), max residual rate %.2e (stats %.2e)",
    name, T, b[1], b[2], b[3], ex[1], ex[2], ex[3], r1, r2))
  check(T > 1 - 1e-9, name .. ": grew for less than one time unit")
  for k = 1, 3 do
    check(rel(b[k], ex[k]) <= 1e-6, string.format("%s: box edge %d = %.9g, expected 2 e^{kT} = %.9g", name, k, b[k], ex[k]))
  end
  check(r1 <= 1e-6 * kmax and r2 <= 1e-6 * kmax, name .. ": residual strain rate " .. math.max(r1, r2) .. " > 1e-6 x rate")
  return b
end
exact_block("fig12b_cube_kpar", 1, 0, 0)      -- POL along x: only x grows
exact_block("fig12c_cube_kper", 0, 1, 1)      -- the plane perpendicular to grad POL grows: square plate
do -- POL along x (kpar 1), POL2 along z (kpar2 0.6), kper 0.2 along y: length > height > width
  local b = exact_block("fig15_cube_two_polarisers", 1, 0.2, 0.6)
  check(b[1] > b[3] and b[3] > b[2], "fig15: not length (x) > height (z) > width (y)")
end

-- fig10a-c: linear gradient bottom -> top: flattened, indented base; the top
-- dominates; residual strain (regional conflict).
do
  local m = run("fig10a_sphere_linear_gradient")
  local top, bot = nearest_initial(m, { 0, 0, 1 }), nearest_initial(m, { 0, 0, -1 })
  local _, _, zt = m:position(top)
  local _, _, zb = m:position(bot)
  local b, lo, hi = bbox(m)
  local sh = m:shape()
  local dent = (zb - lo[3]) / b[3]
  local r = max_residual(m)
  print(string.format("fig10a: top pole moved %+.3f, bottom pole %+.3f; centroid z %.3f (height %.3f); "
    .. "bottom pole %.3f above the lowest point (%.1f%% of the height); max residual rate %.3f",
    zt - 1, zb + 1, sh.centroid[3], b[3], zb - lo[3], 100 * dent, r))
  check(zt - 1 > 2 * math.abs(zb + 1), "fig10a: the top pole should move much more than the bottom pole")
  check(sh.centroid[3] > 0.1 * b[3], "fig10a: the centroid should move up")
  -- measured 5.6% at T = 3; margin for a different mesh or solver tolerance
  check(dent > 0.02, "fig10a: no indentation at the base")
  check(r > 0.05, "fig10a: residual strain should be clearly non-zero")
end

-- fig10d-f: north-pole source: an egg, blunt end up (more volume above the
-- mid-height, elongated along the vertical).
do
  local m = run("fig10d_sphere_pole_source")
  local b, lo, hi = bbox(m)
  local zmid = (lo[3] + hi[3]) / 2
  local above, below = 0, 0
  for e = 1, m:nelements() do
    local a, bb, c, d = m:element(e)
    local z = 0
    for _, v in ipairs { a, bb, c, d } do z = z + select(3, m:position(v)) / 4 end
    if z > zmid then above = above + m:volume(e) else below = below + m:volume(e) end
  end
  local sh = m:shape()
  local r = max_residual(m)
  print(string.format("fig10d: height %.3f, width %.3f x %.3f; volume above / below mid-height %.3f; "
    .. "long axis (%.2f, %.2f, %.2f); max residual rate %.3f",
    b[3], b[1], b[2], above / below, sh.axes[1][1], sh.axes[1][2], sh.axes[1][3], r))
  check(above / below > 1.15, "fig10d: not asymmetric along the vertical (measured 1.30)")
  check(b[3] / b[1] > 1.1 and b[3] / b[2] > 1.1, "fig10d: not elongated along the vertical (measured 1.18)")
  check(math.abs(sh.axes[1][3]) > 0.99, "fig10d: the long axis is not vertical")
  check(r > 0.05, "fig10d: residual strain should be clearly non-zero")
end

-- fig13 and fig16e-g run with dynamic refinement and are grown
-- much further: their checks (the same forms, tighter thresholds, plus the
-- minimum quality throughout the run) are in tests/lua/refined_scenes.lua.

print("run times:")
for _, l in ipairs(times) do print("  " .. l) end
print(string.format("  total %.1f s", total))
if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
