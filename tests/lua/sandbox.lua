-- The sandbox of `sprout run` / sprout.run_model: every model in hostile/
-- is refused with its own message when sandboxed, and the trusted ones
-- that can run safely do; the limits hold in both modes; and no script,
-- trusted or not, crashes the host through the binding's userdata (run
-- under ASan in the sanitizer build).
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local H = src .. "/tests/lua/hostile/"
local failures = 0
local function check(c, msg)
  if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end
end
local function tmpdir()
  local d = os.tmpname(); os.remove(d); assert(os.execute("mkdir -p '" .. d .. "'")); return d
end
local DEFAULTS = { lua_instruction_limit = sprout.option("lua_instruction_limit"),
                   lua_memory_mib = sprout.option("lua_memory_mib") }

local function run(name, args)
  args = args or {}
  local dir = tmpdir()
  args.outdir, args.quiet, args.steps = dir .. "/out", true, args.steps or 1
  local ok, err = pcall(sprout.run_model, H .. name .. ".lua", args)
  sprout.options(DEFAULTS)
  return ok, tostring(err), dir
end

local function refused(name, pattern, args)
  local ok, err = run(name, args)
  check(not ok, name .. ": ran sandboxed")
  check(ok or err:find(pattern), name .. ": message does not match '" .. pattern .. "': " .. err)
  if not ok and err:find(pattern) then print(string.format("ok   %-16s %s", name, (err:gsub("\n.*", "")))) end
end

local function runs_trusted(name, args)
  args = args or {}
  args.trusted = true
  local ok, err = run(name, args)
  check(ok, name .. ": trusted run failed: " .. err)
  if ok then print(string.format("ok   %-16s runs trusted", name)) end
end

local LIMIT = { { "lua_instruction_limit", 1e7 } }
local MEM = { { "lua_memory_mib", 64 } }
refused("os_execute", "attempt to index a nil value %(global 'os'%)")
refused("io_popen", "attempt to index a nil value %(global 'io'%)")
refused("io_open", "attempt to index a nil value %(global 'io'%)")
refused("loadlib", "attempt to index a nil value %(global 'package'%)")
refused("require_so", "require 'lpeg': a sandboxed model can require only \"sprout\"")
refused("debug_lib", "attempt to index a nil value %(global 'debug'%)")
refused("load_binary", "binary chunks are refused in a sandboxed model")
refused("dump_load", "binary chunks are refused in a sandboxed model")
refused("loop", "^step 2: interaction function exceeded the instruction limit of 10000000 %(option lua_instruction_limit%)$",
        { set = LIMIT, steps = 3 })
refused("memory_bomb", "^step 1: interaction function exceeded the Lua memory limit of 64 MiB %(option lua_memory_mib%)$",
        { set = MEM })
refused("top_loop", "^[^:]*top_loop%.lua: the model's top level exceeded the instruction limit of 10000000 %(option lua_instruction_limit%)",
        { set = LIMIT })
refused("own_limits", "option lua_instruction_limit: a sandboxed model cannot change its own limits")
refused("own_limits_call", "option lua_memory_mib: a sandboxed model cannot change its own limits")
refused("finalizer", "__gc metamethods are not allowed in a sandboxed model")
-- a mesh reader's message quotes what it could not parse: not to a
-- sandboxed model (it could read the start of any file), in full to a
-- trusted one
do
  local ok, err = run("read_any_file")
  check(not ok and err:find("expected $MeshFormat, got (text not shown to a sandboxed model)", 1, true)
        and not err:find("root:", 1, true), "read_any_file: sandboxed message: " .. err)
  local tok, terr = run("read_any_file", { trusted = true })
  check(not tok and terr:find("got 'root:", 1, true), "read_any_file: trusted message: " .. terr)
  if not ok and not err:find("root:", 1, true) and terr:find("got 'root:", 1, true) then
    print("ok   read_any_file    the quoted text left out when sandboxed, shown when trusted")
  end
end
refused("string_meta", "attempt to index a nil value")
refused("load_model", "attempt to call a nil value %(field 'load_model'%)")
refused("run_anywhere", "attempt to call a nil value %(field 'run'%)")
refused("bad_name", "name must be a plain file name")
refused("render_escape", "m:render: '../escaped.png' refused: empty, '.' and '..' components are not allowed")
refused("show", "m:show: not available in a sandboxed model")
refused("state_escape", "write_state: '../escaped.state' refused: empty, '.' and '..' components are not allowed")
refused("vtu_escape", "write_vtu: '../escaped.vtu' refused: empty, '.' and '..' components are not allowed")
check(string.format("%d", 3) == "3", "the host's string.format was changed by a model")

-- the limits hold for trusted models too, and the user can lift them
refused("loop", "^step 2: interaction function exceeded the instruction limit of 10000000", { set = LIMIT, steps = 3, trusted = true })
refused("memory_bomb", "exceeded the Lua memory limit of 64 MiB", { set = MEM, trusted = true })
local ok, err = pcall(sprout.options, { lua_instruction_limit = -1 })
check(not ok and err:find("option lua_instruction_limit: want an integer >= 0, got '%-1'"), "negative limit: " .. tostring(err))
ok, err = pcall(sprout.options, { lua_instruction_limitt = 1 })
check(not ok and err:find("unknown option 'lua_instruction_limitt'"), "unknown option: " .. tostring(err))
check(sprout.options().lua_memory_mib == "2048" or sprout.options().lua_memory_mib == "2048.0", "options() lists lua_memory_mib")

for _, name in ipairs { "os_execute", "io_popen", "io_open", "loadlib", "debug_lib", "dump_load", "own_limits" } do
  runs_trusted(name)
end

-- writing: inside the output directory only, without following links
do
  local dir = tmpdir()
  assert(os.execute("mkdir -p '" .. dir .. "/out' '" .. dir .. "/elsewhere' && ln -s ../elsewhere '" .. dir ..
                    "/out/dirlink' && ln -s ../elsewhere/file '" .. dir .. "/out/filelink'"))
  local ok, err = pcall(sprout.run_model, H .. "output_escape.lua", { outdir = dir .. "/out", quiet = true })
  check(ok, "output_escape: " .. tostring(err))
  local f = io.open(dir .. "/out/refusals.txt")
  check(f, "output_escape: no refusals.txt in the output directory")
  local got = {}
  if f then for line in f:lines() do local k, v = line:match("^(.-)\t(.*)$"); got[k] = v end f:close() end
  local want = {
    ["../escaped.txt"] = "'%.%.' components are not allowed", ["/tmp/escaped.txt"] = "give a name relative to the output directory",
    ["a/../../escaped.txt"] = "'%.%.' components are not allowed", ["./x.txt"] = "'%.' and", [""] = "give a name relative",
    ["dirlink/escaped.txt"] = "dirlink is not a directory %(or is a symbolic link%)", filelink = "is a symbolic link %(refused%)",
    write_vtu = "write_vtu: '%.%./escaped.write_vtu' refused", write_msh = "write_msh: '%.%./escaped.write_msh' refused",
  }
  for k, pat in pairs(want) do
    check(got[k] and got[k]:find(pat), string.format("open_output('%s'): want /%s/, got %s", k, pat, tostring(got[k])))
  end
  local p = io.popen("find '" .. dir .. "' -name 'escaped*' | wc -l")
  check(tonumber(p:read("a")) == 0, "output_escape: a file escaped the output directory")
  p:close()
  os.execute("rm -rf '" .. dir .. "'")
  print("ok   output_escape    every escape refused, nothing written outside")
end
do
  local dir = tmpdir()
  local ok, err = pcall(sprout.run_model, H .. "outputs.lua", { outdir = dir .. "/out", quiet = true })
  check(ok, "outputs: " .. tostring(err))
  local f = io.open(dir .. "/out/volumes.csv")
  local lines = 0
  if f then for _ in f:lines() do lines = lines + 1 end f:close() end
  check(lines == 2, "outputs: volumes.csv should have 2 lines, has " .. lines)
  for _, p in ipairs { "extra/step1.vtu", "extra/step2.vtu", "mesh.msh", "outputs.pvd" } do
    local g = io.open(dir .. "/out/" .. p); check(g, "outputs: no " .. p); if g then g:close() end
  end
  os.execute("rm -rf '" .. dir .. "'")
  print("ok   outputs          open_output, write_vtu and write_msh inside the output directory")
end
ok, err = pcall(sprout.open_output, "x.txt")
check(not ok and err:find("no output directory yet"), "open_output outside a run: " .. tostring(err))

-- ------------------------------------------------------------- userdata
-- A swapped metatable never makes one type be read as another.
local function raises(f, pat, what)
  local ok, err = pcall(f)
  check(not ok and tostring(err):find(pat), what .. ": want an error /" .. pat .. "/, got " .. tostring(err))
end
local m = sprout.cube { divisions = 2 }
local K = m:field("KPAR")
local mesh_mt, view_mt = debug.getmetatable(m), debug.getmetatable(K)
local v2 = m:field("KPER")
debug.setmetatable(v2, mesh_mt)
raises(function() return v2:nvertices() end, "sprout.mesh expected, got sprout.view", "view as a mesh")
raises(function() return v2:step() end, "sprout.mesh expected, got sprout.view", "view as a mesh, step")
raises(function() return mesh_mt.__gc(v2) end, "sprout.mesh expected, got sprout.view", "mesh __gc on a view")
raises(function() return v2:output("polarity", 1) end, "sprout.mesh expected", "view as a mesh, output")
local m2 = sprout.cube { divisions = 2 }
debug.setmetatable(m2, view_mt)
raises(function() return m2[1] end, "sprout.view expected, got sprout.mesh", "mesh as a view")
raises(function() m2[1] = 3 end, "sprout.view expected, got sprout.mesh", "mesh as a view, write")
raises(function() return #m2 end, "sprout.view expected, got sprout.mesh", "mesh as a view, #")
local tf = io.tmpfile()
debug.setmetatable(tf, mesh_mt)
raises(function() return tf:nvertices() end, "sprout.mesh expected, got userdata", "file as a mesh")
local t = setmetatable({}, mesh_mt)
raises(function() return t:nvertices() end, "sprout.mesh expected, got table", "table as a mesh")
raises(function() return sprout.run { mesh = K } end, "sprout.mesh expected, got sprout.view", "run of a view")
-- the context in the registry, replaced
local reg = debug.getregistry()
local ctx = reg["sprout.ctx.instance"]
reg["sprout.ctx.instance"] = K
raises(function() return sprout.cube { divisions = 2 } end, "context of this Lua state is gone", "forged context")
reg["sprout.ctx.instance"] = ctx
-- a destroyed mesh, through its views
local m3 = sprout.cube { divisions = 2 }
local K3 = m3:field("KPAR")
mesh_mt.__close(m3)
raises(function() return K3[1] end, "mesh of this view has been destroyed", "view of a closed mesh")
raises(function() return m3:nvertices() end, "mesh has been destroyed", "closed mesh")
-- a rule that frees, resets or steps its own mesh, or runs another
local m4 = sprout.cube { divisions = 2 }
raises(function() m4:step(function(mm) mesh_mt.__gc(mm) end) end, "cannot destroy a mesh that is in a step", "gc in a step")
raises(function() m4:step(function(mm) mm:reset() end) end, "reset: the mesh is in a step", "reset in a step")
raises(function() m4:step(function(mm) mm:step() end) end, "step: a step is already in progress", "step in a step")
raises(function() m4:step(function(mm) sprout.run { mesh = m2 } end) end, "run: a step is already in progress", "run in a step")
raises(function() m4:vertices_where(function() mesh_mt.__close(m4); return true end) end, "mesh has been destroyed",
       "predicate closing its mesh")
-- index lists whose metamethods close the mesh
local m5 = sprout.cube { divisions = 2 }
local K5 = m5:field("KPAR")
raises(function() K5:fill(1, setmetatable({}, { __len = function() return 3 end,
  __index = function(_, i) if i == 2 then mesh_mt.__close(m5) end return i end })) end,
  "mesh of this view has been destroyed", "fill list closing its mesh")
raises(function() sprout.mesh_from_arrays(setmetatable({}, { __len = function() return 3 * 2 ^ 40 end, __index = function() return 0 end }),
                                          { 1, 2, 3, 4 }) end, "more than 2147483647 vertices", "mesh_from_arrays with a lying __len")
raises(function() sprout.mesh_from_arrays({ 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1 }, { 1, 2, 3, 2 ^ 32 + 1 }) end,
       "tets%[4%] = 4294967297 out of range 1..4", "connectivity beyond int")
raises(function() sprout.cube { divisions = 2 ^ 32 + 2 } end, "'divisions' = 4294967298 out of range", "divisions beyond int")
raises(function() sprout.sphere { resolution = 0 / 0 } end, "'resolution' must be an integer, got [-]?nan", "NaN resolution")
-- their own metatables back, so that the mesh and the file are freed (a
-- mesh left with the view's would leak: it is the script's doing)
debug.setmetatable(m2, mesh_mt)
debug.setmetatable(tf, debug.getmetatable(io.stdout)); tf:close()
collectgarbage(); collectgarbage() -- the forged objects' finalizers run (and refuse) here
print("ok   userdata         forged and swapped userdata, freed meshes, reentrant steps: errors, no crash")

-- ----------------------------------------------------------- view index
local n = m:nvertices()
raises(function() return K[2 ^ 62] end, "KPAR: index 4611686018427387904 out of range 1.." .. n .. "$", "K[2^62]")
raises(function() K[2 ^ 62] = 1 end, "KPAR: index 4611686018427387904 out of range 1.." .. n .. "$", "K[2^62] = 1")
raises(function() return K[math.mininteger] end, "KPAR: index %-9223372036854775808 out of range", "K[mininteger]")
raises(function() return K[0] end, "KPAR: index 0 out of range 1.." .. n, "K[0]")
check(K[n + 1] == nil, "K[n+1] reads nil, as a sequence's does")
raises(function() return K[n + 2] end, "KPAR: index " .. (n + 2) .. " out of range 1.." .. n, "K[n+2]")
raises(function() K[n + 1] = 1 end, "KPAR: index " .. (n + 1) .. " out of range 1.." .. n, "K[n+1] = 1")
do -- ipairs walks a view to its end, in scripts and models as in the REPL
  local count, sum = 0, 0
  for i, v in ipairs(K) do count = count + 1; sum = sum + v; check(v == K[i], "ipairs value " .. i) end
  check(count == n, "ipairs over a view visited " .. count .. " of " .. n)
  local X = m:coords()
  local c2 = 0
  for _ in ipairs(X) do c2 = c2 + 1 end
  check(c2 == n, "ipairs over a coordinate view visited " .. c2)
end
raises(function() return K[1.5] end, "KPAR: index 1.5 is not an integer %(valid 1.." .. n .. "%)", "K[1.5]")
raises(function() K[1.5] = 1 end, "KPAR: index 1.5 is not an integer", "K[1.5] = 1")
raises(function() return K[0 / 0] end, "KPAR: index [-]?nan is not an integer", "K[nan]")
raises(function() return K[2 ^ 63] end, "KPAR: index 9.2233720368548e%+18 out of range", "K[2^63]")
raises(function() return K[true] end, "KPAR: index must be an integer in 1.." .. n .. ", got boolean", "K[true]")
raises(function() local X = m:coords(); X[1] = 0 end, "x: vertex positions are read%-only", "X[1] = 0")
raises(function() K:fill(1, { 1, 2.5 }) end, "KPAR:fill: index 2.5 is not an integer", "fill 2.5")
raises(function() m:clamp("KPAR", { 2 ^ 40 }) end, "clamp KPAR: index 1099511627776 out of range", "clamp 2^40")
raises(function() m:position(2 ^ 40) end, "vertex 1099511627776 out of range 1.." .. n, "position 2^40")
K[2.0] = 7
check(K[2] == 7 and K[2.0] == 7, "K[2.0] is K[2]")
print("ok   view index       2^62, 1.5, NaN, 2^63, true: errors naming the index and 1.." .. n)

if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
