-- Growth is not disturbed by refinement: under uniform isotropic growth with
-- refinement on, the body stays an exact similarity of its initial state
-- (new vertices get interpolated initial positions by the same stencil, so
-- x = c + s (x0 - c0) must hold at every vertex, old and new), and the
-- stage statistics report the splits.
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end

-- exactness of the remeshing is checked, so the solves go to 1e-12, not the default 1e-8
sprout.options { dt = 0.1, growth_mode = "exponential", poisson = 0.3, refine = 1, refine_length = 0.45, tolerance = 1e-12 }
local m = sprout.sphere { radius = 1, resolution = 3 }
local ne0 = m:nelements()
local split = 0
for s = 1, 12 do
  m:step(function(m) m:growth(1, 1, 1) end)
  split = split + m:stats().edges_split
end
-- x = t + s x0 at every vertex for one translation t (butterfly bulges
-- move the volume centroid, which the step keeps fixed, so t is fitted)
local scale = math.exp(1.2)
local t, n = { 0, 0, 0 }, m:nvertices()
for i = 1, n do
  local p, p0 = { m:position(i) }, { m:initial_position(i) }
  for k = 1, 3 do t[k] = t[k] + (p[k] - scale * p0[k]) / n end
end
local err = 0
for i = 1, n do
  local p, p0 = { m:position(i) }, { m:initial_position(i) }
  for k = 1, 3 do err = math.max(err, math.abs(p[k] - t[k] - scale * p0[k])) end
end
local qmin = 1
for e = 1, m:nelements() do qmin = math.min(qmin, m:quality(e)) end
print(string.format("uniform growth with refinement: %d -> %d elements (%d edges split), max |x - similarity| / scale = %.3e, min quality %.3f",
  ne0, m:nelements(), split, err / scale, qmin))
check(m:nelements() > 2 * ne0, "refinement did not happen")
check(split > 0, "stats do not report the splits")
check(err <= 1e-9 * scale, "not a similarity after refinement")
check(m:stats().max_residual_strain_rate <= 1e-8, "residual strain after refinement")
sprout.options { refine = 0, refine_length = 0 }
if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
