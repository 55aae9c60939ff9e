-- Retained residual strain (formulation step 5): with retention S = 1 the
-- residual of one step is carried into the next, rotated with the tissue:
-- the stored residual_strain equals residual_strain_rate * dt turned by the
-- element's rotation (same norm and trace, different entries where the
-- tissue rotates); with S = 0 it is stored unrotated and not used, and the
-- two runs differ from the second step on.
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end

local function rule(m)
  local X, Y, Z = m:initial_coords()
  local g = function(i) return (X[i] + 1) / 2 end -- fig09's gradient: rotation and residual
  m:growth(g, g, g)
end

local function run(S, steps)
  sprout.options { dt = 0.1, retention = S, poisson = 0.3, growth_mode = "exponential", steps = 0 }
  local m = sprout.cube { semidiameter = 1, divisions = 4 }
  for s = 1, steps do m:step(rule) end
  return m
end

local m1 = run(1, 1)
-- the rate is kept in single precision: equal to its 24 bits
local FLT = 2 ^ -24
local norm_err, trace_err, differ, vmax, rmax = 0, 0, 0, 0, 0
for e = 1, m1:nelements() do
  local R = { m1:output("residual_strain", e) }
  local Rr = { m1:output("residual_strain_rate", e) }
  local n1, n2, t1, t2, d = 0, 0, R[1] + R[5] + R[9], 0.1 * (Rr[1] + Rr[5] + Rr[9]), 0
  for k = 1, 9 do n1 = n1 + R[k] ^ 2; n2 = n2 + (0.1 * Rr[k]) ^ 2; d = math.max(d, math.abs(R[k] - 0.1 * Rr[k])) end
  norm_err = math.max(norm_err, math.abs(math.sqrt(n1) - math.sqrt(n2)))
  rmax = math.max(rmax, math.sqrt(n1))
  trace_err = math.max(trace_err, math.abs(t1 - t2))
  differ = math.max(differ, d)
  local w = { m1:output("vorticity", e) }
  vmax = math.max(vmax, math.sqrt(w[1] ^ 2 + w[2] ^ 2 + w[3] ^ 2))
end
print(string.format("S = 1: |QRQ^T| - |R| <= %.2e, trace difference <= %.2e, entries differ by up to %.2e (max vorticity %.3f)",
  norm_err, trace_err, differ, vmax))
print(string.format("  (largest |R| %.3e: single precision's rounding of the rate %.1e)", rmax, rmax * FLT))
check(rmax > 0 and norm_err < 8 * FLT * rmax and trace_err < 8 * FLT * rmax,
  "the stored residual is not a rotation of the step's residual")
check(differ > 1e-6, "the residual was not rotated although the tissue rotates")

local m0 = run(0, 1)
local same, big = 0, 0
for e = 1, m0:nelements() do
  local R = { m0:output("residual_strain", e) }
  local Rr = { m0:output("residual_strain_rate", e) }
  for k = 1, 9 do
    same = math.max(same, math.abs(R[k] - 0.1 * Rr[k]))
    big = math.max(big, math.abs(R[k]))
  end
end
print(string.format("S = 0: stored residual vs the rate x dt: %.2e (largest entry %.3e)", same, big))
check(big > 0 and same <= 2 * FLT * big, "with S = 0 the residual is stored as it is")

-- the retained strain changes the next steps
local a, b = run(1, 3), run(0, 3)
local dx = 0
for i = 1, a:nvertices() do
  local p, q = { a:position(i) }, { b:position(i) }
  for k = 1, 3 do dx = math.max(dx, math.abs(p[k] - q[k])) end
end
print(string.format("positions after 3 steps, S = 1 vs S = 0: max difference %.3e", dx))
check(dx > 1e-4, "retention had no effect")
sprout.options { retention = 0 }
if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
