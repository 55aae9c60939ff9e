-- The most Lua instructions one call of each shipped model's interaction
-- function runs (and its top level), over its whole run: what the default
-- of option lua_instruction_limit must stay well above.
--   build/sprout script tests/lua/lib/instructions.lua [MODEL.lua ...]
-- Counts in steps of 100 instructions (a count hook), with the limit off.
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local models = { ... }
if #models == 0 then
  local p = io.popen("ls " .. src .. "/models/*.lua")
  for path in p:lines() do models[#models + 1] = path end
  p:close()
end
local DEFAULTS = {}
for _, o in ipairs(sprout.option_help()) do DEFAULTS[o.name] = tonumber(o.default) or o.default end
local count = 0
local function counted(f, ...)
  count = 0
  debug.sethook(function() count = count + 100 end, "", 100)
  local r = table.pack(pcall(f, ...))
  debug.sethook()
  if not r[1] then error(r[2], 0) end
  return count, table.unpack(r, 2, r.n)
end
local worst, worst_name = 0, ""
for _, path in ipairs(models) do
  sprout.options(DEFAULTS)
  sprout.options { lua_instruction_limit = 0 }
  local name = path:match("([^/]+)%.lua$")
  local top, model = counted(function() return sprout.load_model(path) end)
  local keys = {}
  for k in pairs(model.options or {}) do keys[#keys + 1] = k end
  table.sort(keys)
  for _, k in ipairs(keys) do sprout.options { [k] = model.options[k] } end
  local most, at, inner = 0, 0, model.interaction
  local dir = os.tmpname(); os.remove(dir)
  sprout.run { mesh = model.mesh, name = name, outdir = dir, quiet = true,
    interaction = inner and function(m, t, dt, step)
      local n = counted(inner, m, t, dt, step)
      if n > most then most, at = n, step end
    end }
  os.execute("rm -rf '" .. dir .. "'")
  print(string.format("%-32s top level %10d   interaction max %10d (step %d, %d vertices at the end)",
                      name, top, most, at, model.mesh:nvertices()))
  if math.max(top, most) > worst then worst, worst_name = math.max(top, most), name end
end
print(string.format("most: %d instructions (%s); default limit %s", worst, worst_name, DEFAULTS.lua_instruction_limit))
