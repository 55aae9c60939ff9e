-- bench/size_sweep.lua: one point of the size sweep (bench/size_sweep.sh).
-- The fig06b rule (isotropic growth at rate r^2, nu = 0, dt 0.1) on a unit
-- sphere of the given resolution, STEPS steps on the default solver path
-- (CG on a stale AMG hierarchy; preconditioner = "amg" so that the
-- smallest sizes take it too), no output during the steps; then one
-- binary .vtu written and timed. Prints one line of "key value" pairs:
-- vertices, elements, the first step, the median of steps 2..STEPS (and
-- its phases), CG iterations, the solver's memory, the peak resident set
-- of the process (MiB) after the mesh, after the first step, after the
-- steps and at the end (after the .vtu).
-- SWEEP_OUTPUTS=none (the environment) runs with option element_outputs =
-- none: the steps keep no per-element outputs; SWEEP_MATRIX=symmetric with
-- option matrix_storage = symmetric.
-- usage: build/sprout script bench/size_sweep.lua RESOLUTION [STEPS [VTU_DIR]]
local res = tonumber(arg and arg[1]) or 10
local steps = tonumber(arg and arg[2]) or 4
local vtudir = arg and arg[3]

local function rule(m, t, dt, step)
  if step > 1 then return end -- fig06b: set once, the pattern moves with the tissue
  local X, Y, Z = m:initial_coords()
  local KP, KP2, KR = m:field("KPAR"), m:field("KPAR2"), m:field("KPER")
  for i = 1, #X do
    local g = X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2
    KP[i], KP2[i], KR[i] = g, g, g
  end
end

local function median(t)
  local s = {}
  for i, v in ipairs(t) do s[i] = v end
  table.sort(s)
  local n = #s
  if n == 0 then return 0 end
  return n % 2 == 1 and s[(n + 1) / 2] or 0.5 * (s[n / 2] + s[n / 2 + 1])
end

local outputs = os.getenv("SWEEP_OUTPUTS") or "all"
local storage = os.getenv("SWEEP_MATRIX") or "full"
sprout.options { dt = 0.1, poisson = 0, preconditioner = "amg", element_outputs = outputs,
                 matrix_storage = storage }
local t0 = sprout.clock()
local m = sprout.sphere { radius = 1, resolution = res }
local t_mesh = sprout.clock() - t0
local rss_mesh = sprout.peak_memory()
local cols = { "t_interaction", "t_assembly", "t_factor", "t_solve", "t_total" }
local rows, its, first = {}, {}, nil
for _, c in ipairs(cols) do rows[c] = {} end
local st, rss_first
for s = 1, steps do
  m:step(rule)
  st = m:stats()
  if s == 1 then rss_first = sprout.peak_memory() end
  its[#its + 1] = st.iterations
  if s == 1 then first = st else
    for _, c in ipairs(cols) do table.insert(rows[c], st[c]) end
  end
end
local rss_steps = sprout.peak_memory()
local t_vtu = 0
if vtudir then
  local f = vtudir .. "/size_sweep_" .. res .. ".vtu"
  t0 = sprout.clock()
  m:write_vtu(f)
  t_vtu = sprout.clock() - t0
  os.remove(f)
end
local out = {
  string.format("resolution %d", res), string.format("outputs %s", outputs), string.format("matrix %s", storage),
  string.format("vertices %d", m:nvertices()),
  string.format("elements %d", m:nelements()), string.format("steps %d", steps),
  string.format("threads %d", st.threads), string.format("mesh_s %.3f", t_mesh),
  string.format("first_s %.3f", first.t_total), string.format("first_setup_s %.3f", first.t_factor),
}
for _, c in ipairs(cols) do out[#out + 1] = string.format("%s_s %.4f", c:sub(3), median(rows[c])) end
out[#out + 1] = string.format("iterations %s", table.concat(its, ","))
out[#out + 1] = string.format("solver_mib %.1f", st.solver_mib)
out[#out + 1] = string.format("vtu_s %.3f", t_vtu)
out[#out + 1] = string.format("rss_mesh_mib %.1f", rss_mesh)
out[#out + 1] = string.format("rss_first_mib %.1f", rss_first)
out[#out + 1] = string.format("rss_steps_mib %.1f", rss_steps)
out[#out + 1] = string.format("rss_mib %.1f", sprout.peak_memory())
print(table.concat(out, "  "))
