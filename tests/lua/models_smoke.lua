-- Each model in models/ (and the tutorial's, docs/tutorial_bulge.lua) as
-- a short smoke test: it loads, runs two steps,
-- writes valid stages; and the fig06 models show the residual pattern the
-- paper describes (sign of the trace of residual_strain_rate =
-- (eps* - sym grad u)/dt: negative = residual tension, the tissue held
-- larger than it would grow to; positive = residual compression).
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end

local function trace_by_radius(m)
  local inner, outer, ni, no = 0, 0, 0, 0
  for e = 1, m:nelements() do
    local a, b, c, d = m:element(e)
    local r = 0
    for _, v in ipairs { a, b, c, d } do
      local x, y, z = m:initial_position(v)
      r = r + math.sqrt(x * x + y * y + z * z) / 4
    end
    local R = { m:output("residual_strain_rate", e) }
    local tr = R[1] + R[5] + R[9]
    if r < 0.4 then inner, ni = inner + tr, ni + 1 elseif r > 0.85 then outer, no = outer + tr, no + 1 end
  end
  return ni > 0 and inner / ni or 0, no > 0 and outer / no or 0
end

local expect = {
  fig06a_sphere_uniform = "zero", fig06b_sphere_r2 = "core_tension", fig06c_sphere_1mr2 = "core_compression",
}
local p = io.popen("ls " .. src .. "/models/*.lua " .. src .. "/docs/tutorial_bulge.lua")
for path in p:lines() do
  local name = path:match("([^/]+)%.lua$")
  local dir = os.tmpname(); os.remove(dir)
  local model = sprout.run_model(path, { outdir = dir, steps = 2, quiet = true })
  local m = model.mesh
  check(m:stepnum() == 2, name .. ": did not run 2 steps")
  local f = io.open(dir .. "/" .. name .. ".pvd"); check(f ~= nil, name .. ": no .pvd")
  if f then local s = f:read("a"); f:close(); check(select(2, s:gsub("<DataSet", "")) == 3, name .. ": .pvd should list 3 stages") end
  local inner, outer = trace_by_radius(m)
  print(string.format("%-24s residual trace: core %+.4f, surface %+.4f", name, inner, outer))
  local e = expect[name]
  if e == "zero" then check(math.abs(inner) < 1e-9 and math.abs(outer) < 1e-9, name .. ": residual should vanish")
  elseif e == "core_tension" then check(inner < 0 and outer > 0, name .. ": core should be in tension, surface in compression")
  elseif e == "core_compression" then check(inner > 0 and outer < 0, name .. ": core should be compressed, surface in tension") end
  os.execute("rm -rf '" .. dir .. "'")
end
p:close()
if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
