-- Pictures from Lua and the CLI: m:render's range is the field's, a
-- stage read back from its .vtu gives the same bytes as the live mesh (in
-- this process and through `sprout render`, with 1 and 2 threads), frames
-- of a series share a range, a contact sheet tiles them, the stats JSON
-- has the stage records and plots as SVG; bad options are errors.
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end
local function read(path)
  local f = io.open(path, "rb"); if not f then return nil end
  local s = f:read("a"); f:close(); return s
end
local function png_size(path)
  local s = read(path)
  if not s or s:sub(1, 8) ~= "\137PNG\r\n\26\n" then return nil end
  return string.unpack(">I4I4", s, 17)
end

local dir = os.tmpname(); os.remove(dir)
local m = sprout.cube { semidiameter = 1, divisions = 3 }
sprout.options { dt = 0.1, steps = 3, output_every = 1 }
local F = m:add_field("F")
sprout.run { mesh = m, outdir = dir, name = "c", stats = dir .. "/c.json", quiet = true,
  interaction = function(m, t, dt, step)
    local X, Y, Z = m:coords()
    for i = 1, #F do F[i] = X[i] + 2 * Z[i] end
    m:growth(function(i) return 0.3 + 0.2 * Z[i] end, nil, 0.1)
  end }

-- the range is the field's, over all vertices
local lo, hi = math.huge, -math.huge
for i = 1, #F do lo, hi = math.min(lo, F[i]), math.max(hi, F[i]) end
local p1, a, b = m:render { path = dir .. "/live.png", field = "F", width = 240, height = 180 }
check(p1 == dir .. "/live.png" and a == lo and b == hi, string.format("range %g..%g, field %g..%g", a, b, lo, hi))
local w, h = png_size(p1)
check(w == 240 and h == 180, "PNG size " .. tostring(w) .. " x " .. tostring(h))
-- a tensor's trace over elements: its range from m:output
local tlo, thi = math.huge, -math.huge
for e = 1, m:nelements() do
  local g = { m:output("resultant_growth", e) }
  local tr = g[1] + g[5] + g[9]
  tlo, thi = math.min(tlo, tr), math.max(thi, tr)
end
local _, ta, tb = m:render { path = dir .. "/trace.png", field = "resultant_growth", section = "z" }
check(ta == tlo and tb == thi, string.format("trace range %g..%g, expected %g..%g", ta, tb, tlo, thi))
local _, za, zb = m:render { path = dir .. "/zz.png", field = "resultant_growth", component = "zz", view = "x" }
check(za < zb, "zz component range " .. za .. ".." .. zb)

-- the last stage read back renders to the same bytes
local stages = sprout.stages(dir, "c")
check(#stages == 4, #stages .. " stages in the .pvd, expected 4")
local back = sprout.read_vtu(stages[#stages])
check(back:nvertices() == m:nvertices() and back:time() == m:time() and back:stepnum() == 3, "read_vtu: sizes, time, step")
local files = sprout.render_vtu(stages[#stages], { path = dir .. "/back.png", field = "F", width = 240, height = 180 })
check(files[1] == dir .. "/back.png" and read(files[1]) == read(p1), "the stage read back does not give the live mesh's bytes")

-- the frames of the series: one range for all (the union), one size
local frames, fa, fb = sprout.render_vtu(stages, { path = dir .. "/frame-%03d.png", field = "F", width = 120, height = 90 })
check(#frames == 4 and frames[4] == dir .. "/frame-003.png", "frames " .. #frames)
local ulo, uhi = math.huge, -math.huge
for _, s in ipairs(stages) do
  local mm = sprout.read_vtu(s)
  local G = mm:field("F")
  for i = 1, #G do ulo, uhi = math.min(ulo, G[i]), math.max(uhi, G[i]) end
end
check(fa == ulo and fb == uhi, string.format("frames' range %g..%g, union %g..%g", fa, fb, ulo, uhi))
for _, f in ipairs(frames) do
  local fw, fh = png_size(f)
  check(fw == 120 and fh == 90, f .. ": size")
  -- every frame records the range it used in its tEXt comment
  local ra, rb = read(f):match("range (%S+) (%S+);")
  check(tonumber(ra) == ulo and tonumber(rb) == uhi, f .. ": range " .. tostring(ra) .. ".." .. tostring(rb))
end
local sheet = sprout.render_vtu(stages, { path = dir .. "/sheet.png", columns = 3, width = 100, height = 80 })
local sw, sh = png_size(sheet[1])
check(sw == 300 and sh == 160, "contact sheet " .. tostring(sw) .. " x " .. tostring(sh))

-- errors
local function fails(pat, f, ...)
  local ok, err = pcall(f, ...)
  check(not ok and tostring(err):find(pat, 1, true), "expected an error matching '" .. pat .. "', got " .. tostring(err))
end
fails("unknown option 'colour'", m.render, m, { path = dir .. "/x.png", colour = 1 })
fails("unknown field 'NOPE'", m.render, m, { path = dir .. "/x.png", field = "NOPE" })
fails("view = 'diagonal' (expected iso", m.render, m, { path = dir .. "/x.png", view = "diagonal" })
fails("component 4 of field 'vorticity' out of range 0..2", m.render, m, { path = dir .. "/x.png", field = "vorticity", component = 5 })
fails("cannot open", sprout.read_vtu, dir .. "/none.vtu")
fails("along the view direction", m.render, m, { path = dir .. "/x.png", view = { 0, 0, 1 }, up = { 0, 0, 2 } })
check(pcall(m.render, m, { path = dir .. "/x.png", view = { 0, 0, 1 } }), "view along z without up (y is up)")

-- the stats JSON's stage records and the summary plot
local js = sprout.json_decode(read(dir .. "/c.json"))
check(#js.stages == 4 and js.stages[4].step == 3 and #js.stages[4].extents == 3, "stats stages")
check(math.abs(js.stages[4].volume - m:shape().volume) < 1e-8 * m:shape().volume, "stage volume")
local svg = read(sprout.plot_stats(dir .. "/c.json", dir .. "/c.svg"))
local _, npoly = svg:gsub("<polyline", "")
check(svg:find("^<svg") and npoly == 6, "summary plot: " .. npoly .. " lines, expected 6")

-- the CLI: the same bytes, for 1 and 2 threads
local exe = io.popen("readlink -f /proc/$PPID/exe"):read("l")
local function sh(cmd) return os.execute(cmd .. " >/dev/null 2>&1") end
for _, n in ipairs { 1, 2 } do
  local out = string.format("%s/cli-%d.png", dir, n)
  local ok = sh(string.format("OMP_NUM_THREADS=%d %q render %q -o %q --field F --size 240x180", n, exe, stages[#stages], out))
  check(ok and read(out) == read(p1), "sprout render with " .. n .. " thread(s): not the live mesh's bytes")
end
check(sh(string.format("%q render %q --section 0,0,1@0,0,0.2 --view iso -o %q", exe, stages[2], dir .. "/s.png")), "render --section")
check(not sh(string.format("%q render %q --size 10x10", exe, stages[2])), "render --size 10x10 should fail")
check(not sh(string.format("%q render %q --bogus", exe, stages[2])), "render --bogus should fail")
check(sh(string.format("%q render --stats %q", exe, dir .. "/c.json")) and read(dir .. "/c.svg"), "render --stats")
-- sprout run --png: a picture beside every stage written, also when the run fails
local mf = io.open(dir .. "/fail.lua", "w")
mf:write([[
local sprout = require "sprout"
return { mesh = sprout.cube { semidiameter = 1, divisions = 2 }, options = { dt = 0.1, steps = 4 },
  interaction = function(m, t, dt, step)
    if step == 3 then error("stop here") end
    m:growth(0.2, nil, 0.1)
  end }
]])
mf:close()
check(not sh(string.format("%q run %q -o %q --png --stats %q", exe, dir .. "/fail.lua", dir .. "/runpng",
  dir .. "/runpng.json")), "the failing run should fail")
for _, n in ipairs { 0, 1, 2 } do
  local png = string.format("%s/runpng/fail-%06d.png", dir, n)
  check(png_size(png) == 800, "run --png: no picture " .. png)
end
check(read(dir .. "/runpng.svg"), "run --png --stats: no summary plot")

-- m:show: writes the picture and starts $SPROUT_VIEWER on it
local f = io.open(dir .. "/show.lua", "w")
f:write(string.format([[
local m = sprout.cube { semidiameter = 1, divisions = 2 }
local p, opened = m:show { path = %q, width = 64, height = 48 }
assert(p == %q and opened, "m:show: " .. tostring(p) .. " " .. tostring(opened))
]], dir .. "/show.png", dir .. "/show.png"))
f:close()
local v = io.open(dir .. "/viewer.sh", "w")
v:write('#!/bin/sh\ncp "$1" "$(dirname "$1")/seen"\n')
v:close()
check(sh(string.format("chmod +x %q && SPROUT_VIEWER=%q %q script %q", dir .. "/viewer.sh", dir .. "/viewer.sh",
  exe, dir .. "/show.lua")), "m:show under SPROUT_VIEWER")
for _ = 1, 50 do if read(dir .. "/seen") then break end os.execute("sleep 0.1") end
check(png_size(dir .. "/seen") == 64, "the viewer was not given the picture")

os.execute("rm -rf '" .. dir .. "'")
if failures > 0 then error(failures .. " check(s) failed") end
print("render: all checks passed")
