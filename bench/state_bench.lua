-- bench/state_bench.lua: size and cost of a state file (docs/checkpoint.md)
-- at the 13k-vertex sphere of bench/step_bench.lua (resolution 11): the
-- fig06b rule with a diffusing, decaying morphogen clamped at a cap and
-- retention 0.5, three steps (so the history, the outputs and both stale
-- AMG hierarchies are there), then m:write_state (temporary file, fsync,
-- rename) and m:read_state (read, verify, rebuild both hierarchies), with
-- a .vtu write of the same stage for comparison. Medians of 5.
-- usage: build/sprout script bench/state_bench.lua [RESOLUTION]
local res = tonumber(arg and arg[1]) or 11
sprout.options { dt = 0.1, poisson = 0, retention = 0.5 }
local m = sprout.sphere { radius = 1, resolution = res }
m:add_field("GF")
m:diffusion("GF", 0.1); m:decay("GF", 0.5)
m:plus_org("GF", m:cap({ 0, 0, 1 }, 0.2))
local function rule(m)
  local X, Y, Z = m:initial_coords()
  local KP, KP2, KR = m:field("KPAR"), m:field("KPAR2"), m:field("KPER")
  for i = 1, #X do
    local g = X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2
    KP[i], KP2[i], KR[i] = g, g, g
  end
end
local steps = {}
for s = 1, 3 do m:step(rule); steps[s] = m:stats().t_total end

local function median(t)
  table.sort(t)
  return t[(#t + 1) // 2]
end
local function size(path)
  local f = assert(io.open(path, "rb"))
  local n = f:seek("end")
  f:close()
  return n
end
local base = os.tmpname()
local st, vtu = base .. ".state", base .. ".vtu"
-- wall time (sprout.clock) and processor time of all threads (os.clock)
local tw, tr, tv, cw, cr = {}, {}, {}, {}, {}
local other = sprout.sphere { radius = 1, resolution = 2 }
-- the writes first: a read gives the context's solver to the mesh read
for k = 1, 5 do
  local t0, c0 = sprout.clock(), os.clock()
  m:write_state(st)
  tw[k], cw[k] = sprout.clock() - t0, os.clock() - c0
  t0 = sprout.clock()
  m:write_vtu(vtu)
  tv[k] = sprout.clock() - t0
end
for k = 1, 5 do
  local t0, c0 = sprout.clock(), os.clock()
  other:read_state(st)
  tr[k], cr[k] = sprout.clock() - t0, os.clock() - c0
end
print(string.format("%d vertices, %d tets, %d threads: state %.1f MB, write %.3f s (processor %.3f s); read and rebuild %.3f s (processor %.3f s); .vtu %.1f MB, %.3f s; step %.3f s (3rd)",
  m:nvertices(), m:nelements(), sprout.threads(), size(st) / 1e6, median(tw), median(cw),
  median(tr), median(cr), size(vtu) / 1e6, median(tv), steps[3]))
os.remove(st); os.remove(vtu); os.remove(base)
