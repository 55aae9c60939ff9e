-- Option element_outputs = none: a step keeps no per-element outputs, and
-- nothing else changes: the same positions, residual strain, displacement
-- rate and step statistics to the bit as a run keeping them (anisotropic
-- growth with retained residual strain, so that the polarity, the rotation
-- of the residual strain and the retained part of the target strain are
-- all on the path); the .vtu leaves the outputs out; asking
-- for them is an error that names the option; a later step with `all`
-- brings them back, equal to the other run's.
local failures = 0
local function check(c, msg)
  if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end
end

local function rule(m)
  local X, Y, Z = m:coords()
  local P, KP, KR = m:field("POL"), m:field("KPAR"), m:field("KPER")
  for i = 1, #X do
    P[i] = X[i] + 0.3 * Z[i]
    KP[i] = 0.4 + 0.2 * Y[i]
    KR[i] = 0.1
  end
end

sprout.options { dt = 0.1, poisson = 0.3, retention = 0.5 }
local A = sprout.sphere { radius = 1, resolution = 4 }
local B = sprout.sphere { radius = 1, resolution = 4 }
local function step_both(outputs_b)
  sprout.options { element_outputs = "all" }
  A:step(rule)
  local sa = A:stats()
  sprout.options { element_outputs = outputs_b }
  B:step(rule)
  local sb = B:stats()
  check(sa.max_residual_strain_rate == sb.max_residual_strain_rate and sa.iterations == sb.iterations,
        string.format("step stats differ: %.17g %d vs %.17g %d", sa.max_residual_strain_rate,
                      sa.iterations, sb.max_residual_strain_rate, sb.iterations))
end

local function same_state(what)
  local nd = 0
  for i = 1, A:nvertices() do
    local a, b = { A:position(i) }, { B:position(i) }
    for k = 1, 3 do if a[k] ~= b[k] then nd = nd + 1 end end
  end
  for e = 1, A:nelements() do
    local a, b = { A:output("residual_strain", e) }, { B:output("residual_strain", e) }
    for k = 1, 9 do if a[k] ~= b[k] then nd = nd + 1 end end
  end
  check(nd == 0, what .. ": " .. nd .. " numbers of the positions and residual strains differ")
end

for _ = 1, 3 do step_both("none") end
same_state("after 3 steps")
local ok, err = pcall(B.output, B, "resultant_growth", 1)
check(not ok and tostring(err):find("element_outputs = none", 1, true),
      "m:output of a dropped output: " .. tostring(err))
check(A:output("resultant_growth", 1) ~= nil, "the run keeping outputs has none")
local dr = { B:displacement_rate(1) }
check(#dr == 3, "the displacement rate is kept")

local dir = os.tmpname()
os.remove(dir)
local fa, fb = dir .. "_a.vtu", dir .. "_b.vtu"
A:write_vtu(fa)
B:write_vtu(fb)
local function slurp(p) local f = assert(io.open(p, "rb")); local s = f:read("a"); f:close(); return s end
local ta, tb = slurp(fa), slurp(fb)
check(ta:find('Name="resultant_growth"', 1, true), "the full .vtu lacks resultant_growth")
for _, name in ipairs { "specified_growth", "resultant_growth", "residual_strain_rate", "vorticity",
                        "polarity", "polarity2" } do
  check(not tb:find('Name="' .. name .. '"', 1, true), ".vtu of element_outputs = none has " .. name)
end
for _, name in ipairs { "displacement_rate", "volume", "quality" } do
  check(tb:find('Name="' .. name .. '"', 1, true), ".vtu of element_outputs = none lacks " .. name)
end
check(#tb < #ta, "the .vtu without outputs is not smaller")
local ok3, err3 = pcall(B.render, B, { path = dir .. ".png", field = "resultant_growth" })
check(not ok3 and tostring(err3):find("element_outputs = none", 1, true),
      "render of a dropped output: " .. tostring(err3))
os.remove(fa); os.remove(fb); os.remove(dir .. ".png")

-- back to all: B's outputs come back, the same as A's
step_both("all")
same_state("after step 4")
local nd = 0
for e = 1, A:nelements() do
  for _, name in ipairs { "specified_growth", "resultant_growth", "residual_strain_rate", "vorticity",
                          "polarity" } do
    local a, b = { A:output(name, e) }, { B:output(name, e) }
    for k = 1, #a do if a[k] ~= b[k] then nd = nd + 1 end end
  end
end
check(nd == 0, nd .. " output numbers differ after a step with all again")
print(string.format("element_outputs: %d vertices, %d elements, 4 steps; .vtu %d bytes with outputs, %d without",
                    A:nvertices(), A:nelements(), #ta, #tb))
if failures > 0 then error(failures .. " failure(s)") end
