-- prelude.lua: conveniences of the sprout module written in Lua, compiled
-- into the binary. Called once with the module table.
local sprout = ...

local MODEL_KEYS = { mesh = true, options = true, interaction = true, name = true,
                     description = true }

-- The sandbox of an untrusted model: the base library without the file
-- loaders, string, table, math and utf8 (copies, so that a model cannot
-- change them for the host), text chunks only, require of "sprout" only,
-- and a sprout module whose meshes write only into the run's output
-- directory (sprout.open_output, m:write_vtu(name)). No io, os, package,
-- debug or coroutine.
local SAFE_BASE = { "assert", "error", "ipairs", "next", "pairs", "pcall", "print", "rawequal",
                    "rawget", "rawlen", "rawset", "select", "tonumber", "tostring", "type",
                    "xpcall", "warn" }
local GC_OPTIONS = { collect = true, count = true, step = true, isrunning = true }

local function copy(t)
  local c = {}
  for k, v in pairs(t) do c[k] = v end
  return c
end

local function sandbox_env()
  local env, module = {}, sprout._sandbox_module()
  for _, k in ipairs(SAFE_BASE) do env[k] = _G[k] end
  env._VERSION = _VERSION
  env.string, env.table, env.math, env.utf8 = copy(string), copy(table), copy(math), copy(utf8)
  -- the metatables of tables only: through a string's, a model would reach
  -- the host's string library
  env.getmetatable = function(v)
    if type(v) == "table" then return getmetatable(v) end
    return nil
  end
  -- no finalizers: they run outside the limits, hooks are off in them
  env.setmetatable = function(t, mt)
    if type(mt) == "table" and rawget(mt, "__gc") ~= nil then
      error("setmetatable: __gc metamethods are not allowed in a sandboxed model", 2)
    end
    return setmetatable(t, mt)
  end
  env.collectgarbage = function(opt, ...)
    opt = opt or "collect"
    if not GC_OPTIONS[opt] then
      error("collectgarbage: option '" .. tostring(opt) .. "' is not available in a sandboxed model", 2)
    end
    return collectgarbage(opt, ...)
  end
  env.load = function(chunk, name, mode, e)
    if (mode ~= nil and mode ~= "t") or (type(chunk) == "string" and chunk:byte(1) == 27) then
      return nil, "load: binary chunks are refused in a sandboxed model (text only)"
    end
    return load(chunk, name, "t", e == nil and env or e)
  end
  env.require = function(name)
    if name == "sprout" then return module end
    error(string.format("require '%s': a sandboxed model can require only \"sprout\" (run it trusted, --trusted, for other modules)",
                        tostring(name)), 2)
  end
  env.sprout = module
  env._G = env
  return env
end

-- Load a model script: it returns a table
--   { mesh = <mesh>, options = { dt = ..., ... }, interaction = function(m, t, dt, step) end }
-- Sandboxed unless opts.trusted. The top level runs under the same limits
-- as an interaction call. The model is read raw (no metamethod of it runs
-- here) into a new table.
function sprout.load_model(path, opts)
  opts = opts or {}
  local trusted = opts.trusted
  local chunk, err
  if trusted then chunk, err = loadfile(path) else chunk, err = loadfile(path, "t", sandbox_env()) end
  if not chunk then error(err, 0) end
  local result = sprout._call_limited(path .. ": the model's top level", chunk, path)
  if type(result) ~= "table" then
    error(path .. ": a model script must return a table { mesh = ..., interaction = ... }", 0)
  end
  local model = {}
  for k, v in next, result do
    if type(k) ~= "string" or not MODEL_KEYS[k] then
      error(string.format("%s: unknown model key '%s' (expected mesh, options, interaction, name, description)",
                          path, type(k) == "string" and k or type(k)), 0)
    end
    model[k] = v
  end
  if model.mesh == nil then error(path .. ": the model has no mesh", 0) end
  if model.interaction ~= nil and type(model.interaction) ~= "function" then
    error(path .. ": interaction must be a function(mesh, t, dt, step)", 0)
  end
  if model.options ~= nil and type(model.options) ~= "table" then
    error(path .. ": options must be a table { name = value, ... }", 0)
  end
  if model.name ~= nil and (type(model.name) ~= "string" or not model.name:match("^[%w_%-][%w_%-%.]*$")) then
    error(path .. ": name must be a plain file name (letters, digits, '_', '-', '.')", 0)
  end
  return model
end

local function set_option(path, k, v)
  local ok, err = pcall(sprout.options, { [k] = v })
  if not ok then error(path .. ": " .. err, 0) end
end

local function is_limit(k) return type(k) == "string" and k:match("^lua_") end

local function run_model(path, args)
  local trusted = args.trusted
  -- the user's limits hold from the model's top level on
  for _, kv in ipairs(args.set or {}) do
    if is_limit(kv[1]) then set_option("--set", kv[1], kv[2]) end
  end
  local base = args.name or path:match("([^/]+)%.lua$") or "model"
  sprout._output_dir(args.outdir or ("out/" .. base))
  local model = sprout.load_model(path, { trusted = trusted })
  -- options in a fixed order, so that errors are deterministic; read raw
  local opts, keys = model.options or {}, {}
  for k in next, opts do
    if type(k) ~= "string" then error(path .. ": option names must be strings", 0) end
    keys[#keys + 1] = k
  end
  table.sort(keys)
  for _, k in ipairs(keys) do
    if not trusted and is_limit(k) then
      error(string.format("%s: option %s: a sandboxed model cannot change its own limits (set it with --set, or run the model trusted)",
                          path, k), 0)
    end
    set_option(path, k, rawget(opts, k))
  end
  for _, kv in ipairs(args.set or {}) do set_option("--set", kv[1], kv[2]) end
  if args.steps then set_option("--steps", "steps", args.steps) end
  local name = args.name or model.name or base
  local outdir = args.outdir or ("out/" .. base)
  local ok, err = pcall(sprout.run, {
    mesh = model.mesh, interaction = model.interaction, name = name,
    outdir = outdir, stats = args.stats, quiet = args.quiet,
    model = path, resume = args.resume, state_every = args.state_every,
  })
  -- args.png (a field name, or "" for the plain shape): a picture of every
  -- stage written, even of a run that failed, next to its .vtu
  -- and, with args.stats, the run's summary plot beside the stats file
  if args.png then
    sprout.render_stages(outdir, name, { field = args.png ~= "" and args.png or nil })
    if args.stats then sprout.plot_stats(args.stats, (args.stats:gsub("%.json$", "")) .. ".svg", name) end
  end
  if not ok then error(err, 0) end
  return model
end

-- The stages of the series outdir/name.pvd, as paths.
function sprout.stages(outdir, name)
  local f = io.open(outdir .. "/" .. name .. ".pvd", "r")
  if not f then return {} end
  local files = {}
  for file in f:read("a"):gmatch('file="([^"]*)"') do files[#files + 1] = outdir .. "/" .. file end
  f:close()
  return files
end

-- A picture per stage of the series (the frames of a movie: one range and
-- framing for all), NAME-000010.png beside NAME-000010.vtu. opts as for
-- render_vtu. Returns the pictures' paths.
function sprout.render_stages(outdir, name, opts)
  local files = sprout.stages(outdir, name)
  if #files == 0 then return {} end
  return (sprout.render_vtu(files, opts or {}))
end

-- For a host application (sprout_lua_model_load): load a model to run on
-- the host's mesh (sprout.host_mesh(), which the script uses instead of a
-- generator of its own), apply its options, return its interaction function.
function sprout._load_host_model(path, trusted)
  local model = sprout.load_model(path, { trusted = trusted })
  local opts, keys = model.options or {}, {}
  for k in next, opts do keys[#keys + 1] = k end
  table.sort(keys)
  for _, k in ipairs(keys) do
    if not trusted and is_limit(k) then
      error(string.format("%s: option %s: a sandboxed model cannot change its own limits", path, k), 0)
    end
    set_option(path, k, rawget(opts, k))
  end
  return model.interaction
end

-- Run a model script. args: outdir, name, steps, stats, quiet, trusted,
-- set = { {key, value}, ... }, png, resume (true: continue from the last
-- state in outdir; "changed": even with the model or options changed),
-- state_every
function sprout.run_model(path, args)
  local ok, res = pcall(run_model, path, args or {})
  sprout._output_dir(nil)
  if not ok then error(res, 0) end
  return res
end

local M = sprout.mesh_methods

-- Vertex sets by region, all on initial positions (so that organisers stay
-- with the tissue). Each returns an array of 1-based vertex indices.

-- within distance d of the plane n.x = c
function M:slab(normal, c, d)
  local nx, ny, nz = normal[1], normal[2], normal[3]
  return self:vertices_where(function(x, y, z) return math.abs(nx * x + ny * y + nz * z - c) <= d end)
end

-- on the face of the bounding box where axis ("x", "y", "z") is at its
-- minimum (side "-") or maximum ("+"), within tol
function M:face(axis, side, tol)
  local k = ({ x = 1, y = 2, z = 3 })[axis]
  if not k then error("face: axis must be 'x', 'y' or 'z'", 2) end
  if side ~= "+" and side ~= "-" then error("face: side must be '+' or '-'", 2) end
  tol = tol or 1e-9
  local lo, hi = math.huge, -math.huge
  for i = 1, self:nvertices() do
    local c = select(k, self:initial_position(i))
    lo, hi = math.min(lo, c), math.max(hi, c)
  end
  local target = side == "+" and hi or lo
  tol = tol * math.max(1, hi - lo)
  return self:vertices_where(function(...) return math.abs(select(k, ...) - target) <= tol end)
end

-- a polar cap: vertices whose projection on the unit vector dir is within
-- `depth` of the extreme
function M:cap(dir, depth)
  local n = math.sqrt(dir[1] ^ 2 + dir[2] ^ 2 + dir[3] ^ 2)
  local dx, dy, dz = dir[1] / n, dir[2] / n, dir[3] / n
  local hi = -math.huge
  for i = 1, self:nvertices() do
    local x, y, z = self:initial_position(i)
    hi = math.max(hi, x * dx + y * dy + z * dz)
  end
  return self:vertices_where(function(x, y, z) return x * dx + y * dy + z * dz >= hi - depth end)
end

-- within distance r of a point
function M:near(p, r)
  return self:vertices_where(function(x, y, z)
    return (x - p[1]) ^ 2 + (y - p[2]) ^ 2 + (z - p[3]) ^ 2 <= r * r
  end)
end

local function vertex_set(m, where, what)
  local t = type(where)
  if t == "function" then return m:vertices_where(where)
  elseif t == "string" then return m:set(where)
  elseif t == "table" then return where end
  error(what .. ": give a vertex list, a set name or a predicate function(x, y, z)", 3)
end

-- Organisers: clamp morphogen `name` at `value` on a vertex set (a list of
-- indices, a named set of an imported mesh, or a predicate on initial
-- position). +ORG holds it high (default 1), -ORG low (default 0).
function M:organiser(name, where, value)
  local verts = vertex_set(self, where, "organiser for " .. name)
  if #verts == 0 then error("organiser for " .. name .. ": the vertex set is empty", 2) end
  self:clamp(name, verts, value)
  return verts
end
function M:plus_org(name, where, value) return M.organiser(self, name, where, value or 1) end
function M:minus_org(name, where, value) return M.organiser(self, name, where, value or 0) end

-- Freeze a morphogen: no more diffusion, decay or production, so its
-- pattern is carried with the tissue (clamps are released).
function M:freeze(name)
  self:diffusion(name, 0)
  self:decay(name, 0)
  self:production(name):fill(0)
  self:unclamp(name)
end

-- Set KPAR, KPAR2, KPER together: numbers (uniform) or functions of the
-- vertex index.
function M:growth(kpar, kpar2, kper)
  local names, values = { "KPAR", "KPAR2", "KPER" }, { kpar, kpar2, kper }
  for k = 1, 3 do -- not ipairs: a nil in the middle (KPAR2 left unset) must not stop the loop
    local v = values[k]
    if v ~= nil then
      local f = self:field(names[k])
      if type(v) == "number" then f:fill(v) else for i = 1, #f do f[i] = v(i) end end
    end
  end
end
