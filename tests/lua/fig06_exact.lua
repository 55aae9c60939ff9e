-- Fig. 6 quantitatively (the exact solutions of docs/formulation-notes.md): the first-step radial displacement
-- rate of a unit sphere under isotropic growth g(r), against
--   u(r) = ((1+nu)/(1-nu)) I(r)/r^2 + (2(1-2nu)/(1-nu)) I(1) r,  I(r) = int_0^r g s^2 ds
-- for g = 1, r^2, 1 - r^2, nu = 0 and 0.3, on four mesh sizes. Asserts the
-- relative RMS error (relative to max |u|) falls at close to second order
-- and is <= 0.5% on the ~10k-vertex sphere. Growth mode linear: the FE
-- answer is then exactly linear in dt, so u/dt is the rate itself.
local cases = {
  { name = "g=1",     g = function(r) return 1 end,        I = function(r) return r^3 / 3 end, exact = true },
  { name = "g=r^2",   g = function(r) return r * r end,    I = function(r) return r^5 / 5 end },
  { name = "g=1-r^2", g = function(r) return 1 - r * r end, I = function(r) return r^3 / 3 - r^5 / 5 end },
}
local resolutions = { 3, 4, 6, 10 }
local failures = 0
local function check(cond, msg)
  if not cond then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end
end

local function exact(c, nu, r)
  if r == 0 then return 0 end
  return (1 + nu) / (1 - nu) * c.I(r) / (r * r) + 2 * (1 - 2 * nu) / (1 - nu) * c.I(1) * r
end

sprout.options { dt = 0.01, growth_mode = "linear", steps = 1 }
print(string.format("%-8s %4s %7s %8s %12s %12s", "case", "nu", "res", "verts", "rel_rms", "max_tangent"))
for _, nu in ipairs { 0, 0.3 } do
  sprout.options { poisson = nu }
  for _, c in ipairs(cases) do
    local errs, sizes = {}, {}
    for k, res in ipairs(resolutions) do
      local m = sprout.sphere { radius = 1, resolution = res }
      m:step(function(m)
        local X, Y, Z = m:initial_coords()
        local KP, KP2, KR = m:field("KPAR"), m:field("KPAR2"), m:field("KPER")
        for i = 1, #X do
          local r = math.sqrt(X[i]^2 + Y[i]^2 + Z[i]^2)
          local g = c.g(r)
          KP[i] = g; KP2[i] = g; KR[i] = g
        end
      end)
      local se, umax, tmax, n = 0, 0, 0, m:nvertices()
      -- the step removes the least-squares rigid motion about the vertex
      -- centroid, which is not exactly the sphere's centre: compare up to
      -- the mean translation, which is itself a rigid motion
      local dx, dy, dz = 0, 0, 0
      for i = 1, n do
        local x, y, z = m:initial_position(i)
        local r = math.sqrt(x * x + y * y + z * z)
        local ux, uy, uz = m:displacement_rate(i)
        local s = r > 0 and exact(c, nu, r) / r or 0
        dx, dy, dz = dx + (ux - s * x) / n, dy + (uy - s * y) / n, dz + (uz - s * z) / n
      end
      for i = 1, n do
        local x, y, z = m:initial_position(i)
        local r = math.sqrt(x * x + y * y + z * z)
        local ux, uy, uz = m:displacement_rate(i)
        ux, uy, uz = ux - dx, uy - dy, uz - dz
        local ue = exact(c, nu, r)
        local ur = r > 0 and (ux * x + uy * y + uz * z) / r or 0
        local ut = r > 0 and math.sqrt(math.max(0, ux * ux + uy * uy + uz * uz - ur * ur)) or 0
        se = se + (ur - ue)^2
        umax = math.max(umax, math.abs(ue))
        tmax = math.max(tmax, ut)
      end
      errs[k] = math.sqrt(se / n) / umax
      sizes[k] = n
      print(string.format("%-8s %4.1f %7d %8d %12.3e %12.3e", c.name, nu, res, n, errs[k], tmax / umax))
      check(m:stats().residual <= 1e-8, "solver residual above 1e-8")
    end
    -- observed order in h ~ n^(-1/3), from the two finest meshes and overall
    local function order(a, b) return -3 * math.log(errs[b] / errs[a]) / math.log(sizes[b] / sizes[a]) end
    local p_all, p_fine = order(1, #errs), order(#errs - 1, #errs)
    print(string.format("  order: overall %.2f, finest pair %.2f", p_all, p_fine))
    if c.exact then -- uniform growth is reproduced exactly on any mesh, to the solve's
      -- tolerance (relative residual 1e-8; errors seen ~1e-9): allow 10 x that
      for k = 1, #errs do check(errs[k] <= 1e-7, string.format("%s nu=%g: error %.3e on an exact case", c.name, nu, errs[k])) end
    else
      check(p_all >= 1.7, string.format("%s nu=%g: order %.2f < 1.7", c.name, nu, p_all))
    end
    check(errs[#errs] <= 0.005, string.format("%s nu=%g: error %.3e > 0.5%% on %d vertices", c.name, nu, errs[#errs], sizes[#sizes]))
    check(sizes[#sizes] >= 9000, "finest sphere has fewer than ~10k vertices")
  end
end
if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
