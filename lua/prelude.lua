-- prelude.lua: conveniences of the sprout module written in Lua, compiled
-- into the binary. Called once with the module table.
local sprout = ...

local MODEL_KEYS = { mesh = true, options = true, interaction = true, name = true,
                     description = true }

-- Load a model script: it returns a table
--   { mesh = <mesh>, options = { dt = ..., ... }, interaction = function(m, t, dt, step) end }
function sprout.load_model(path)
  local chunk, err = loadfile(path)
  if not chunk then error(err, 0) end
  local model = chunk(path) -- errors carry the script's file:line and traceback
  if type(model) ~= "table" then
    error(path .. ": a model script must return a table { mesh = ..., interaction = ... }", 0)
  end
  for k in pairs(model) do
    if not MODEL_KEYS[k] then
      error(string.format("%s: unknown model key '%s' (expected mesh, options, interaction, name, description)",
                          path, tostring(k)), 0)
    end
  end
  if model.mesh == nil then error(path .. ": the model has no mesh", 0) end
  if model.interaction ~= nil and type(model.interaction) ~= "function" then
    error(path .. ": interaction must be a function(mesh, t, dt, step)", 0)
  end
  return model
end

local function set_option(path, k, v)
  local ok, err = pcall(sprout.options, { [k] = v })
  if not ok then error(path .. ": " .. err, 0) end
end

-- Run a model script. args: outdir, name, steps, stats, set = { key = value },
-- resume (continue from the last state in outdir), state_every
function sprout.run_model(path, args)
  args = args or {}
  local model = sprout.load_model(path)
  -- options in a fixed order, so that errors are deterministic
  local keys = {}
  for k in pairs(model.options or {}) do keys[#keys + 1] = k end
  table.sort(keys)
  for _, k in ipairs(keys) do set_option(path, k, model.options[k]) end
  for _, kv in ipairs(args.set or {}) do set_option("--set", kv[1], kv[2]) end
  if args.steps then set_option("--steps", "steps", args.steps) end
  local name = args.name or model.name or path:match("([^/]+)%.lua$") or "model"
  sprout.run {
    mesh = model.mesh, interaction = model.interaction, name = name,
    outdir = args.outdir or ("out/" .. name), stats = args.stats, quiet = args.quiet,
    model = path, resume = args.resume, state_every = args.state_every,
  }
  return model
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
