-- Values that can only fail are refused when they are set, with the valid
-- range; a run never silently truncates its file names, never overflows its
-- step count, and never writes a non-finite number.
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end

-- 1. options refused when set, naming the option and the range
local bad = {
  { "poisson", -1 }, { "poisson", 0.5 }, { "dt", 0 }, { "dt", -0.1 }, { "dt", math.huge }, { "dt", 0 / 0 },
  { "young", math.huge }, { "young", 0 }, { "tolerance", 1e-16 }, { "stop", math.huge },
  { "steps", 1.5 }, { "threads", -1 }, { "max_step_growth", 0 }, { "output_every", 0 },
}
for _, kv in ipairs(bad) do
  local ok, err = pcall(sprout.options, { [kv[1]] = kv[2] })
  check(not ok and tostring(err):find(kv[1], 1, true) and tostring(err):find("refused", 1, true)
        and tostring(err):find("[%[%(].*,.*[%]%)]"),
        string.format("%s = %s accepted or unclear: %s", kv[1], tostring(kv[2]), tostring(err)))
end
for _, kv in ipairs { { "poisson", -0.99 }, { "poisson", 0.4999 }, { "tolerance", 1e-13 }, { "dt", 1e-6 },
                      { "threads", 1 }, { "threads", 0 } } do
  local ok, err = pcall(sprout.options, { [kv[1]] = kv[2] })
  check(ok, string.format("%s = %s refused: %s", kv[1], tostring(kv[2]), tostring(err)))
end
sprout.options { poisson = 0.3, tolerance = 1e-8, threads = 0 }

local function grow(m) m:growth(1, 1, 1) end
local tmp = os.tmpname(); os.remove(tmp)

-- 2. a stop time that is more steps than a run can count
sprout.options { dt = 0.1, stop = 1e10, steps = 0 }
local ok, err = pcall(sprout.run, { mesh = sprout.cube { divisions = 1 }, interaction = grow,
                                    outdir = tmp .. "-stop", name = "s", quiet = true })
check(not ok and tostring(err):find("more than", 1, true), "stop = 1e10 not refused: " .. tostring(err))

-- 3. a long output folder (~1,100 characters): every stage its own file
local parts = {}
for i = 1, 5 do parts[i] = string.rep(string.char(96 + i), 200) end
local long = tmp .. "-long/" .. table.concat(parts, "/")
sprout.options { dt = 0.1, steps = 3, stop = 1 }
sprout.run { mesh = sprout.cube { divisions = 1 }, interaction = grow, outdir = long, name = "long", quiet = true }
local seen = 0
for s = 0, 3 do
  local f = io.open(string.format("%s/long-%06d.vtu", long, s))
  if f then seen = seen + 1; f:close() end
end
local pvd = io.open(long .. "/long.pvd"); local pvdtext = pvd and pvd:read("a") or ""; if pvd then pvd:close() end
local _, entries = pvdtext:gsub("<DataSet", "")
check(seen == 4 and entries == 4, string.format("long folder (%d chars): %d of 4 stages, %d .pvd entries", #long, seen, entries))

-- 4. exponential growth until double precision overflows: the step that
-- would give an infinite volume is refused, naming step and element, and
-- no stage written before holds inf or nan
sprout.options { dt = 0.4, steps = 3000, output_every = 50, output_format = "ascii" }
local dir = tmp .. "-overflow"
ok, err = pcall(sprout.run, { mesh = sprout.cube { divisions = 1 }, interaction = grow, outdir = dir,
                              name = "o", quiet = true })
-- (where the overflow shows first depends on the build's arithmetic: the
-- solve's sums, a displacement, a volume; each names the step)
local e4 = tostring(err)
check(not ok and (e4:find("non%-finite") or e4:find("not finite")) and e4:find("step %d+"),
      "overflow not refused clearly: " .. tostring(err))
local nfiles, dirty = 0, 0
for s = 0, 3000 do
  local f = io.open(string.format("%s/o-%06d.vtu", dir, s))
  if f then
    nfiles = nfiles + 1
    local text = f:read("a"); f:close()
    if text:find("[Ii]nf") or text:find("[Nn]a[Nn]") then dirty = dirty + 1 end
  end
end
check(nfiles >= 5 and dirty == 0, string.format("overflow run: %d stages written, %d with inf/nan", nfiles, dirty))
print(string.format("run_limits: %d bad options refused; long folder %d chars; overflow refused after %d stages: %s",
  #bad, #long, nfiles, tostring(err):match("[^\n]*")))
os.execute("rm -rf '" .. tmp .. "-long' '" .. dir .. "' '" .. tmp .. "-stop'")
if failures > 0 then error(failures .. " failures") end
