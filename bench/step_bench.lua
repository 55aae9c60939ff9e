-- bench/step_bench.lua: per-step cost of the fig06b rule (isotropic growth
-- at rate r^2) on a sphere, with a diffusing, decaying morphogen clamped at
-- a polar cap alongside (so diffusion is costed too), split into
-- interaction, diffusion, assembly, preconditioner (factorization or AMG
-- setup), solve and output, for three solver paths (a fresh Cholesky
-- factor every step; CG on a stale Cholesky factor; CG on a stale AMG
-- hierarchy), with peak memory; then, on a ~100k-vertex sphere, the AMG
-- path's step and the interaction loop alone.
-- usage: build/sprout script bench/step_bench.lua [RESOLUTION [STEPS [BIGRES]]]
--    or: build/sprout script bench/step_bench.lua phases [RESOLUTION [STEPS [THREADS]]]
-- The second form (for bench/compare_builds.sh) runs the stale-AMG path
-- alone, without output, and prints one line of "phase seconds" pairs:
-- the medians over steps 2..STEPS, and the threads the last step used
-- (THREADS sets option threads: 0, the default, adapts to the load).
local phases = arg and arg[1] == "phases"
local a0 = phases and 1 or 0
local res = tonumber(arg and arg[a0 + 1]) or 11
local steps = tonumber(arg and arg[a0 + 2]) or (phases and 12 or 10)
local bigres = tonumber(arg and arg[3]) or 22
local threads = phases and tonumber(arg[4]) or 0

local function rule(m)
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

local cols = { "t_interaction", "t_diffusion", "t_assembly", "t_factor", "t_solve", "t_output", "t_total" }
local PATHS = { direct = { "direct", "cholesky" }, stale = { "stale", "cholesky" }, amg = { "stale", "amg" } }
local function run_path(path, res, steps, no_output)
  sprout.options { dt = 0.1, poisson = 0, solver = PATHS[path][1], preconditioner = PATHS[path][2],
    threads = threads }
  local m = sprout.sphere { radius = 1, resolution = res }
  m:add_field("GF")
  m:diffusion("GF", 0.1); m:decay("GF", 0.5)
  m:plus_org("GF", m:cap({ 0, 0, 1 }, 0.2))
  local rows, first, its, last = {}, nil, {}, nil
  for _, c in ipairs(cols) do rows[c] = {} end
  local out = os.tmpname()
  for s = 1, steps do
    m:step(rule)
    local st = m:stats()
    last = st
    st.t_output = 0
    if not no_output then
      local t0 = sprout.clock()
      m:write_vtu(out)
      st.t_output = sprout.clock() - t0
      st.t_total = st.t_total + st.t_output
    end
    if s == 1 then first = st else
      for _, c in ipairs(cols) do table.insert(rows[c], st[c]) end
      its[#its + 1] = st.iterations
    end
  end
  os.remove(out)
  return { rows = rows, first = first, its = its, nv = m:nvertices(), ne = m:nelements(), last = last }
end
if phases then
  local r = run_path("amg", res, steps, true)
  local out = {}
  for _, c in ipairs { "t_interaction", "t_diffusion", "t_assembly", "t_solve", "t_total" } do
    out[#out + 1] = string.format("%s %.4f", c:sub(3), median(r.rows[c]))
  end
  out[#out + 1] = string.format("threads %d", r.last.threads)
  print(table.concat(out, "  "))
  return
end
local results = {}
for _, p in ipairs { "direct", "stale", "amg" } do results[p] = run_path(p, res, steps) end
local r = results.stale
print(string.format("sphere resolution %d: %d vertices, %d tets; %d steps per solver path; first step (symbolic analysis, first factor) apart; %d threads",
  res, r.nv, r.ne, steps, sprout.threads()))
print(string.format("%-12s %12s %14s %14s %14s", "phase", "first (stale)", "fresh Cholesky", "stale Cholesky", "stale AMG"))
for _, c in ipairs(cols) do
  print(string.format("%-12s %10.4f s %12.4f s %12.4f s %12.4f s", c:sub(3), r.first[c], median(results.direct.rows[c]),
    median(r.rows[c]), median(results.amg.rows[c])))
end
local function no_output(p) return median(results[p].rows.t_total) - median(results[p].rows.t_output) end
print(string.format("step without output (median): fresh Cholesky %.4f s, stale Cholesky %.4f s, stale AMG %.4f s",
  no_output("direct"), no_output("stale"), no_output("amg")))
print(string.format("CG iterations per step: stale Cholesky %s; stale AMG %s", table.concat(r.its, " "),
  table.concat(results.amg.its, " ")))
local a = results.amg
print(string.format("diffusion / elastic (assembly + preconditioner + solve), stale AMG path: %.3f",
  median(a.rows.t_diffusion) / (median(a.rows.t_assembly) + median(a.rows.t_factor) + median(a.rows.t_solve))))
print(string.format("peak memory so far %.0f MiB", sprout.peak_memory()))

-- ~100k vertices: the AMG path (a Cholesky factor costs minutes and GB here)
local b = run_path("amg", bigres, 6)
print(string.format("%d vertices, %d tets, stale AMG, 6 steps: first step %.2f s (setup %.2f s); median of steps 2-6 %.3f s without output (solve %.3f s, %s CG iterations); peak memory %.0f MiB",
  b.nv, b.ne, b.first.t_total - b.first.t_output, b.first.t_factor,
  median(b.rows.t_total) - median(b.rows.t_output), median(b.rows.t_solve), table.concat(b.its, " "), sprout.peak_memory()))

-- the interaction loop alone, ~100k vertices
local big = sprout.sphere { radius = 1, resolution = bigres }
local times = {}
for k = 1, 5 do
  local t0 = sprout.clock()
  rule(big)
  times[k] = sprout.clock() - t0
end
print(string.format("interaction loop (fig06b rule) on %d vertices: median %.4f s over 5 runs; %.1f x less than a step of that mesh (stale AMG, no output)",
  big:nvertices(), median(times), (median(b.rows.t_total) - median(b.rows.t_output)) / median(times)))
