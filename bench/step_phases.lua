-- bench/step_phases.lua: the fig06b rule plus a diffusing, decaying
-- morphogen clamped at a polar cap (bench/step_bench.lua's stale-AMG path),
-- STEPS steps; prints the median over steps 2..STEPS of each phase of
-- m:stats() on one line ("name seconds" pairs), for bench/compare_builds.sh.
-- usage: build/sprout script bench/step_phases.lua [RESOLUTION [STEPS]]
local res = tonumber(arg and arg[1]) or 11
local steps = tonumber(arg and arg[2]) or 12
local function rule(m)
  local X, Y, Z = m:initial_coords()
  local KP, KP2, KR = m:field("KPAR"), m:field("KPAR2"), m:field("KPER")
  for i = 1, #X do
    local g = X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2
    KP[i], KP2[i], KR[i] = g, g, g
  end
end
sprout.options { dt = 0.1, poisson = 0 }
local m = sprout.sphere { radius = 1, resolution = res }
m:add_field("GF")
m:diffusion("GF", 0.1); m:decay("GF", 0.5)
m:plus_org("GF", m:cap({ 0, 0, 1 }, 0.2))
local keys = { "t_interaction", "t_diffusion", "t_assembly", "t_solve", "t_total" }
local acc = {}
for _, k in ipairs(keys) do acc[k] = {} end
for s = 1, steps do
  m:step(rule)
  local st = m:stats()
  if s > 1 then for _, k in ipairs(keys) do table.insert(acc[k], st[k]) end end
end
local out = {}
for _, k in ipairs(keys) do
  local t = acc[k]
  table.sort(t)
  out[#out + 1] = string.format("%s %.4f", k:sub(3), #t % 2 == 1 and t[(#t + 1) // 2] or 0.5 * (t[#t // 2] + t[#t // 2 + 1]))
end
print(table.concat(out, "  "))
