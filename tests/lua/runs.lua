-- Runs in one Lua state do not leak options into each other; model
-- parameters reach the model's top level and its interaction function;
-- constructors and table arguments refuse keys they do not know.
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end

local tmp = os.tmpname(); os.remove(tmp)
local function write(path, text) local f = assert(io.open(path, "w")); f:write(text); f:close() end
local function stages(dir, name) return sprout.stages(dir, name) end

-- 1. the leak: a refined model with its own dt/steps/stop, then a plain one
-- that sets only dt; the second runs as the defaults and its own dt say
os.execute("mkdir -p " .. tmp)
write(tmp .. "/refined.lua", [[
local sprout = require "sprout"
return { mesh = sprout.cube { divisions = 2 },
  options = { dt = 0.25, steps = 3, refine = 1, refine_length = 0.3, stop = 5 },
  interaction = function(m) m:growth(1, 1, 1) end }
]])
write(tmp .. "/plain.lua", [[
local sprout = require "sprout"
return { mesh = sprout.cube { divisions = 2 }, options = { dt = 0.1 },
  interaction = function(m) m:growth(1, 1, 1) end }
]])
local defaults = sprout.options()
local first = sprout.run_model(tmp .. "/refined.lua", { outdir = tmp .. "/o1", quiet = true })
check(first.mesh:nelements() > 48, "the refined model was not refined: " .. first.mesh:nelements())
local after = sprout.options()
for k, v in pairs(defaults) do
  check(after[k] == v, string.format("option %s leaked: %s before, %s after a run", k, v, tostring(after[k])))
end
local second = sprout.run_model(tmp .. "/plain.lua", { outdir = tmp .. "/o2", quiet = true })
check(second.mesh:nelements() == 48, "the plain model was refined too: " .. second.mesh:nelements() .. " elements")
-- its own dt and the default stop (1): 10 steps of 0.1
check(second.mesh:stepnum() == 10 and math.abs(second.mesh:time() - 1) < 1e-9,
      string.format("the plain model ran %d steps to t = %g (want 10 to 1)", second.mesh:stepnum(), second.mesh:time()))
check(#stages(tmp .. "/o2", "plain") == 11, "plain: " .. #stages(tmp .. "/o2", "plain") .. " stages, want 11")
-- a failed run restores them too
local ok = pcall(sprout.run_model, tmp .. "/refined.lua", { outdir = tmp .. "/o3", quiet = true, set = { { "poisson", 0.7 } } })
check(not ok, "poisson = 0.7 was accepted")
check(sprout.option("dt") == tonumber(defaults.dt) and sprout.option("refine") == 0,
      "a failed run left its options: dt " .. sprout.option("dt") .. ", refine " .. sprout.option("refine"))
-- load_model applies the model's options (and leaves them: it is not a run)
local lm = sprout.load_model(tmp .. "/refined.lua")
check(sprout.option("dt") == 0.25 and sprout.option("refine") == 1, "load_model did not apply the model's options")
sprout.options(defaults)

-- 2. parameters: defaults, overrides by params and by set, in the top level
-- and the interaction function, sandboxed; unknown names refused
write(tmp .. "/param.lua", [[
local sprout = require "sprout"
local P = sprout.params { rate = { 1, "growth rate" }, divisions = 2, shape = "cube", grow = true }
return { mesh = sprout.cube { divisions = P.divisions }, options = { dt = 0.1, steps = 2 },
  interaction = function(m) if P.grow then m:growth(P.rate, P.rate, P.rate) end end }
]])
local function volume(args)
  args.quiet = true
  local model = sprout.run_model(tmp .. "/param.lua", args)
  return model.mesh:shape().volume, model
end
local v1, m1 = volume { outdir = tmp .. "/p1" }
check(m1.params.rate == 1 and m1.params.divisions == 2 and m1.params.grow == true, "defaults not used")
check(#m1.param_list == 4 and m1.param_list[3].name == "rate" and m1.param_list[3].help == "growth rate",
      "param_list is not the four declared, sorted, with help")
-- isotropic exponential growth at rate k for T = 0.2: volume 8 e^{3 k T}
check(math.abs(v1 - 8 * math.exp(0.6)) < 1e-6 * v1, "rate 1: volume " .. v1)
local v2, m2 = volume { outdir = tmp .. "/p2", params = { rate = 2 } }
check(math.abs(v2 - 8 * math.exp(1.2)) < 1e-6 * v2, "--param rate=2: volume " .. v2)
local v3, m3 = volume { outdir = tmp .. "/p3", set = { { "divisions", 3 }, { "grow", "false" }, { "poisson", 0.2 } } }
check(m3.mesh:nelements() == 6 * 27 and math.abs(v3 - 8) < 1e-9 and m3.params.grow == false,
      "--set divisions=3 grow=false: " .. m3.mesh:nelements() .. " elements, volume " .. v3)
for _, bad in ipairs {
  { { params = { rte = 2 } }, "no parameter rte" },
  { { params = { rate = "fast" } }, "parameter rate wants a number, got 'fast'" },
  { { params = { grow = "maybe" } }, "parameter grow wants true or false" },
  { { set = { { "rte", 2 } } }, "unknown option 'rte'" },
} do
  local ok2, err = pcall(sprout.run_model, tmp .. "/param.lua", { outdir = tmp .. "/pe", quiet = true, params = bad[1].params, set = bad[1].set })
  check(not ok2 and tostring(err):find(bad[2], 1, true), "not refused as '" .. bad[2] .. "': " .. tostring(err))
end
check(select(2, pcall(sprout.run_model, tmp .. "/param.lua", { outdri = "x" })):find("unknown argument 'outdri'", 1, true),
      "run_model accepted an unknown argument")
check(select(2, pcall(sprout.load_model, tmp .. "/param.lua", { trused = true })):find("unknown argument 'trused'", 1, true),
      "load_model accepted an unknown argument")
-- outside a model load, sprout.params gives the defaults
local d = sprout.params { a = { 3, "x" }, b = "s" }
check(d.a == 3 and d.b == "s", "sprout.params outside a load")
-- a sweep: one folder per value
local last, all = sprout.run_model(tmp .. "/param.lua", { outdir = tmp .. "/sw", quiet = true, sweep = { "rate", { 1, 2 } } })
check(#all == 2 and all[2].params.rate == 2 and #stages(tmp .. "/sw/rate=1", "param") == 3
      and #stages(tmp .. "/sw/rate=2", "param") == 3, "the sweep did not write rate=1 and rate=2")

-- 3. every constructor and table argument checks its keys
for _, case in ipairs {
  { function() return sprout.sphere { r = 2, res = 2 } end, "sphere: unknown key 'r" },
  { function() return sprout.cube { foo = 3 } end, "cube: unknown key 'foo' (expected semidiameter, divisions)" },
  { function() return sprout.box { half = { 1, 1, 1 }, divisions = { 8, 2 } } end, "box: 'divisions' must be a table of three numbers" },
  { function() return sprout.box { half = { 1, 1, 1, 1 } } end, "box: 'half' must be a table of three numbers" },
  { function() return sprout.box { halves = { 1, 1, 1 } } end, "box: unknown key 'halves'" },
  { function() return sprout.sphere { radius = "big" } end, "sphere: 'radius' must be a number, got string" },
  { function() return sprout.cube { [1] = 2 } end, "cube: unknown key 'number'" },
  { function() return sprout.run { mesh = sprout.cube { divisions = 1 }, out = "x" } end, "run: unknown key 'out'" },
  { function() return sprout.params { rate = { 1, "h", extra = 1 } } end, "got key 'extra'" },
} do
  local ok3, err = pcall(case[1])
  check(not ok3 and tostring(err):find(case[2], 1, true) and not tostring(err):find("#-1", 1, true),
        "not refused as '" .. case[2] .. "': " .. tostring(err))
end
check(sprout.sphere { radius = 2, resolution = 2 }:shape().extents[1] > 3, "sphere{radius = 2} is not of radius 2")

os.execute("rm -rf " .. tmp)
if failures > 0 then error(failures .. " failures") end
print("runs: ok")
