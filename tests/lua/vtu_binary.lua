-- The default binary .vtu: every DataArray decodes (base64, UInt64 byte
-- count header) to exactly the mesh's values: points, connectivity and a
-- morphogen, bit for bit.
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end
local B64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"
local dec = {}
for i = 1, 64 do dec[B64:byte(i)] = i - 1 end
local function unbase64(s)
  s = s:gsub("%s", "")
  local out = {}
  for i = 1, #s, 4 do
    local a, b, c, d = s:byte(i, i + 3)
    local v = dec[a] << 18 | dec[b] << 12 | (dec[c] or 0) << 6 | (dec[d] or 0)
    out[#out + 1] = string.char(v >> 16 & 255)
    if c ~= 61 then out[#out + 1] = string.char(v >> 8 & 255) end
    if d ~= 61 then out[#out + 1] = string.char(v & 255) end
  end
  return table.concat(out)
end
local function array(text, name, fmt)
  local body = text:match('Name="' .. name .. '"[^>]*format="binary">%s*(.-)%s*</DataArray>')
  check(body ~= nil, "no binary array " .. name)
  body = body:gsub("%s", "")
  -- one base64 stream: padding only at its very end
  local eq = body:find("=", 1, true)
  check(eq == nil or eq >= #body - 1, name .. ": '=' inside the base64 stream, at " .. tostring(eq))
  local raw = unbase64(body)
  local nbytes = string.unpack("<I8", raw)
  check(nbytes == #raw - 8, name .. ": header says " .. nbytes .. " bytes, payload has " .. (#raw - 8))
  local vals, pos = {}, 9
  while pos <= #raw do
    local v
    v, pos = string.unpack(fmt, raw, pos)
    vals[#vals + 1] = v
  end
  return vals
end

local m = sprout.cube { semidiameter = 1, divisions = 2 }
sprout.options { dt = 0.1, output_format = "binary" }
local P = m:field("POL")
for i = 1, #P do P[i] = math.sin(i) / 3 end
m:step(function(m) m:growth(0.3, 0.2, 0.1) end)
local path = os.tmpname()
m:write_vtu(path)
local f = assert(io.open(path, "rb")); local text = f:read("a"); f:close(); os.remove(path)
local pts = array(text, "Points", "<d")
check(#pts == 3 * m:nvertices(), "point count")
local exact = true
for i = 1, m:nvertices() do
  local x, y, z = m:position(i)
  exact = exact and pts[3 * i - 2] == x and pts[3 * i - 1] == y and pts[3 * i] == z
end
check(exact, "points not bit-exact")
local pol = array(text, "POL", "<d")
local pe = #pol == m:nvertices()
for i = 1, #P do pe = pe and pol[i] == P[i] end
check(pe, "POL not bit-exact")
local conn = array(text, "connectivity", "<i8")
local ce = #conn == 4 * m:nelements()
for e = 1, m:nelements() do
  local a, b, c, d = m:element(e)
  ce = ce and conn[4 * e - 3] == a - 1 and conn[4 * e - 2] == b - 1 and conn[4 * e - 1] == c - 1 and conn[4 * e] == d - 1
end
check(ce, "connectivity differs")
local types = array(text, "types", "<B")
check(#types == m:nelements() and types[1] == 10, "types")
-- the element outputs are kept as floats and written as Float32
check(text:find('type="Float32" Name="specified_growth"', 1, true), "specified_growth not Float32")
local g = array(text, "specified_growth", "<f")
check(#g == 9 * m:nelements() and math.abs(g[1] - m:output("specified_growth", 1)) == 0, "specified_growth")
print(string.format("binary .vtu decodes exactly: %d points, %d cells", m:nvertices(), m:nelements()))

-- a mesh whose cell arrays exceed the writer's 3 MiB encoding pieces, so
-- that several pieces join up: every value of a 9-component array and the
-- points, bit for bit
local big = sprout.sphere { radius = 1, resolution = 15 }
big:step(function(m)
  local X, Y, Z = m:initial_coords()
  local K, K2 = m:field("KPAR"), m:field("KPER")
  for i = 1, #X do K[i], K2[i] = X[i] ^ 2 + 0.1 * Y[i], 0.2 * Z[i] ^ 2 end
end)
path = os.tmpname()
big:write_vtu(path)
f = assert(io.open(path, "rb")); text = f:read("a"); f:close(); os.remove(path)
local ne = big:nelements()
check(9 * 4 * ne > 3 * 1024 * 1024, "the test mesh is too small to need several pieces")
local G = array(text, "resultant_growth", "<f")
local ge = #G == 9 * ne
for e = 1, ne do
  local t = { big:output("resultant_growth", e) }
  for k = 1, 9 do ge = ge and G[9 * (e - 1) + k] == t[k] end
end
check(ge, "resultant_growth of the large mesh not bit-exact")
pts = array(text, "Points", "<d")
exact = #pts == 3 * big:nvertices()
for i = 1, big:nvertices() do
  local x, y, z = big:position(i)
  exact = exact and pts[3 * i - 2] == x and pts[3 * i - 1] == y and pts[3 * i] == z
end
check(exact, "points of the large mesh not bit-exact")
print(string.format("large binary .vtu (%d cells, %.1f MiB per 9-component array) decodes exactly",
  ne, 9 * 8 * ne / 2 ^ 20))
if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
