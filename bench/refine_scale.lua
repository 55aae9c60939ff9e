-- bench/refine_scale.lua: a refined run that grows past 10^6 vertices.
-- Uniform isotropic growth at rate K (exact: every length times e^{K t})
-- on a unit sphere of the given resolution, refinement on (edges longer
-- than REFINE_LENGTH split after every step, butterfly surface), as many
-- elements allowed as it makes; STEPS steps of dt 0.1 on the default
-- solver path. Prints one line per step (vertices, elements, edges split,
-- the step's time and its refinement's, CG iterations, the peak resident
-- set so far) and, at the end, the volume against the exact e^{3 K t}
-- times the initial one; with VTU_DIR, the last stage written there as a
-- binary .vtu and as a Gmsh .msh, and the .msh read back (counts and
-- volume compared).
-- usage: build/sprout script bench/refine_scale.lua RES STEPS [REFINE_LENGTH [K [VTU_DIR]]]
local res = tonumber(arg and arg[1]) or 10
local steps = tonumber(arg and arg[2]) or 3
local h = 1 / res
local L = tonumber(arg and arg[3]) or 1.2 * h -- the longest initial edge is about 1.3 h
local K = tonumber(arg and arg[4]) or 1
local vtudir = arg and arg[5]
sprout.options { dt = 0.1, poisson = 0.3, refine = 1, refine_length = L,
                 refine_max_elements = 100000000, output_format = "binary" }
local t0 = sprout.clock()
local m = sprout.sphere { radius = 1, resolution = res }
print(string.format("mesh: resolution %d, %d vertices, %d elements, %.2f s, refine_length %.4f",
                    res, m:nvertices(), m:nelements(), sprout.clock() - t0, L))
local V0 = m:shape().volume
local function rule(mm) mm:growth(K, K, K) end
for s = 1, steps do
  m:step(rule)
  local st = m:stats()
  print(string.format("step %d: %d vertices, %d elements, %d edges split, step %.2f s "
                      .. "(refine %.2f, solve %.2f, %d its), peak %.0f MiB",
                      s, st.vertices, st.elements, st.edges_split, st.t_total, st.t_refine,
                      st.t_solve, st.iterations, sprout.peak_memory()))
end
local V = m:shape().volume
local exact = V0 * math.exp(3 * K * m:time())
print(string.format("volume %.6f, exact %.6f (e^{3Kt} V0): relative error %.2e",
                    V, exact, math.abs(V - exact) / exact))
if vtudir then
  local f = vtudir .. "/refine_scale.vtu"
  t0 = sprout.clock()
  m:write_vtu(f)
  local tw = sprout.clock() - t0
  local fh = io.open(f, "rb")
  local bytes = fh:seek("end")
  fh:close()
  print(string.format("vtu: %s, %.0f MiB, written in %.2f s; peak %.0f MiB", f, bytes / 1048576, tw,
                      sprout.peak_memory()))
  local g = vtudir .. "/refine_scale.msh"
  t0 = sprout.clock()
  m:write_msh(g)
  local tm = sprout.clock() - t0
  t0 = sprout.clock()
  local back = sprout.load_msh(g)
  local tr = sprout.clock() - t0
  local Vb = back:shape().volume
  print(string.format("msh: written in %.2f s, read back in %.2f s: %d vertices, %d elements "
                      .. "(%s), volume relative difference %.1e; peak %.0f MiB", tm, tr,
                      back:nvertices(), back:nelements(),
                      (back:nvertices() == m:nvertices() and back:nelements() == m:nelements())
                        and "the same" or "DIFFERENT", math.abs(Vb - V) / V, sprout.peak_memory()))
  os.remove(f)
  os.remove(g)
end
