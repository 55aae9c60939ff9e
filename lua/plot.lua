-- plot.lua: the summary of a run over time as an SVG, from the stats JSON
-- that sprout_run writes (its "stages" records: volume, principal extents,
-- max residual strain rate; its "steps": the time of each step). Compiled
-- into the binary; called once with the module table.
local sprout = ...

-- A small JSON reader (objects, arrays, numbers, strings, true/false/null),
-- enough for the stats file; errors name the byte offset.
local function decode(s)
  local pos = 1
  local function fail(what) error(string.format("stats JSON: %s at byte %d", what, pos), 0) end
  local function ws() pos = s:find("[^ \t\r\n]", pos) or #s + 1 end
  local value
  local function str()
    local out, i = {}, pos + 1
    while true do
      local c = s:sub(i, i)
      if c == "" then fail("unterminated string") end
      if c == '"' then pos = i + 1; return table.concat(out) end
      if c == "\\" then
        local e = s:sub(i + 1, i + 1)
        local map = { n = "\n", t = "\t", r = "\r", b = "\b", f = "\f" }
        if e == "u" then out[#out + 1] = "?"; i = i + 6
        else out[#out + 1] = map[e] or e; i = i + 2 end
      else
        out[#out + 1] = c; i = i + 1
      end
    end
  end
  function value()
    ws()
    local c = s:sub(pos, pos)
    if c == "{" then
      local t = {}
      pos = pos + 1; ws()
      if s:sub(pos, pos) == "}" then pos = pos + 1; return t end
      while true do
        ws()
        if s:sub(pos, pos) ~= '"' then fail("expected a key") end
        local k = str(); ws()
        if s:sub(pos, pos) ~= ":" then fail("expected ':'") end
        pos = pos + 1
        t[k] = value(); ws()
        local d = s:sub(pos, pos); pos = pos + 1
        if d == "}" then return t end
        if d ~= "," then fail("expected ',' or '}'") end
      end
    elseif c == "[" then
      local t = {}
      pos = pos + 1; ws()
      if s:sub(pos, pos) == "]" then pos = pos + 1; return t end
      while true do
        t[#t + 1] = value(); ws()
        local d = s:sub(pos, pos); pos = pos + 1
        if d == "]" then return t end
        if d ~= "," then fail("expected ',' or ']'") end
      end
    elseif c == '"' then return str()
    elseif s:sub(pos, pos + 3) == "true" then pos = pos + 4; return true
    elseif s:sub(pos, pos + 4) == "false" then pos = pos + 5; return false
    elseif s:sub(pos, pos + 3) == "null" then pos = pos + 4; return nil
    else
      local num = s:match("^-?%d+%.?%d*[eE]?[-+]?%d*", pos)
      if not num or num == "" then fail("unexpected '" .. c .. "'") end
      pos = pos + #num
      return tonumber(num) or fail("bad number '" .. num .. "'")
    end
  end
  local v = value(); ws()
  if pos <= #s then fail("trailing text") end
  return v
end
sprout.json_decode = decode

local function fmt(v)
  if v == 0 then return "0" end
  return (string.format("%.4g", v))
end

local function esc(s) return (tostring(s):gsub("&", "&amp;"):gsub("<", "&lt;"):gsub(">", "&gt;")) end

-- one panel at (x0, y0) of size w x h: series = { {xs, ys, colour, label}, ... }
local function panel(out, x0, y0, w, h, title, series, logy)
  local xlo, xhi, ylo, yhi = math.huge, -math.huge, math.huge, -math.huge
  for _, s in ipairs(series) do
    for i = 1, #s[1] do
      local y = s[2][i]
      if not logy or y > 0 then
        xlo, xhi = math.min(xlo, s[1][i]), math.max(xhi, s[1][i])
        ylo, yhi = math.min(ylo, y), math.max(yhi, y)
      end
    end
  end
  local L, R, T, B = 62, 12, 26, 30
  out[#out + 1] = string.format('<text x="%d" y="%d" font-size="14" font-weight="bold">%s</text>',
    x0 + L, y0 + 17, esc(title))
  out[#out + 1] = string.format('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="#444"/>',
    x0 + L, y0 + T, w - L - R, h - T - B)
  if xlo > xhi then
    out[#out + 1] = string.format('<text x="%d" y="%d" font-size="12">no data</text>', x0 + L + 10, y0 + h / 2)
    return
  end
  if xhi == xlo then xhi = xlo + 1 end
  local f = logy and math.log or function(v) return v end
  local fl, fh = f(ylo), f(yhi)
  if fh == fl then fl, fh = fl - 0.5 * math.max(1e-12, math.abs(fl)), fh + 0.5 * math.max(1e-12, math.abs(fh)) end
  local function X(v) return x0 + L + (v - xlo) / (xhi - xlo) * (w - L - R) end
  local function Y(v) return y0 + h - B - (f(v) - fl) / (fh - fl) * (h - T - B) end
  for _, s in ipairs(series) do
    local pts = {}
    for i = 1, #s[1] do
      if not logy or s[2][i] > 0 then pts[#pts + 1] = string.format("%.2f,%.2f", X(s[1][i]), Y(s[2][i])) end
    end
    out[#out + 1] = string.format('<polyline fill="none" stroke="%s" stroke-width="1.8" points="%s"/>',
      s[3], table.concat(pts, " "))
  end
  local ytop, ybot = logy and math.exp(fh) or fh, logy and math.exp(fl) or fl
  out[#out + 1] = string.format('<text x="%d" y="%d" font-size="11" text-anchor="end">%s</text>',
    x0 + L - 4, y0 + T + 10, fmt(ytop))
  out[#out + 1] = string.format('<text x="%d" y="%d" font-size="11" text-anchor="end">%s</text>',
    x0 + L - 4, y0 + h - B, fmt(ybot))
  out[#out + 1] = string.format('<text x="%d" y="%d" font-size="11">%s</text>', x0 + L, y0 + h - B + 14, fmt(xlo))
  out[#out + 1] = string.format('<text x="%d" y="%d" font-size="11" text-anchor="end">%s</text>',
    x0 + w - R, y0 + h - B + 14, fmt(xhi))
  out[#out + 1] = string.format('<text x="%d" y="%d" font-size="11" text-anchor="middle">t</text>',
    x0 + (L + w - R) / 2, y0 + h - B + 14)
  local lx = x0 + L + 8
  for _, s in ipairs(series) do
    if s[4] then
      out[#out + 1] = string.format('<text x="%d" y="%d" font-size="11" fill="%s">%s</text>', lx, y0 + T + 14, s[3], esc(s[4]))
      lx = lx + 8 * #s[4] + 14
    end
  end
end

-- sprout.plot_stats(stats.json, summary.svg [, title]): volume, principal
-- extents, max residual strain rate and step time against t.
function sprout.plot_stats(json_path, svg_path, title)
  local f, err = io.open(json_path, "r")
  if not f then error(err, 2) end
  local d = decode(f:read("a"))
  f:close()
  if type(d) ~= "table" or type(d.stages) ~= "table" then
    error(json_path .. ": no \"stages\" records (a stats file of sprout run --stats)", 2)
  end
  local t, V, e1, e2, e3, r = {}, {}, {}, {}, {}, {}
  for _, s in ipairs(d.stages) do
    t[#t + 1], V[#V + 1], r[#r + 1] = s.t, s.volume, s.max_residual
    e1[#e1 + 1], e2[#e2 + 1], e3[#e3 + 1] = s.extents[1], s.extents[2], s.extents[3]
  end
  local ts, st = {}, {}
  for _, s in ipairs(d.steps or {}) do ts[#ts + 1], st[#st + 1] = s.t, s.total end
  local W, H = 760, 500
  local out = {
    string.format('<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d" font-family="sans-serif">', W, H, W, H),
    string.format('<rect width="%d" height="%d" fill="white"/>', W, H),
    string.format('<text x="%d" y="18" font-size="15" text-anchor="middle">%s</text>', W / 2,
      esc(title or json_path:match("([^/]+)$"))),
  }
  local pw, ph = W / 2, (H - 24) / 2
  panel(out, 0, 24, pw, ph, "volume", { { t, V, "#3b528b" } })
  panel(out, pw, 24, pw, ph, "principal extents", {
    { t, e1, "#440154", "1st" }, { t, e2, "#21918c", "2nd" }, { t, e3, "#c8a800", "3rd" } })
  panel(out, 0, 24 + ph, pw, ph, "max |residual strain rate|", { { t, r, "#b4002d" } })
  panel(out, pw, 24 + ph, pw, ph, "step time (s, log)", { { ts, st, "#333333" } }, true)
  out[#out + 1] = "</svg>\n"
  local tmp = svg_path .. ".tmp"
  local g, gerr = io.open(tmp, "w")
  if not g then error(gerr, 2) end
  g:write(table.concat(out, "\n"))
  local ok, werr = g:close()
  if not ok then os.remove(tmp); error(werr, 2) end
  local rok, rerr = os.rename(tmp, svg_path)
  if not rok then os.remove(tmp); error(rerr, 2) end
  return svg_path
end
