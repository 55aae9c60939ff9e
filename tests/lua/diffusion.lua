-- Morphogen dynamics (formulation step 2 and 3): exact linear steady profile
-- between clamped faces; cosh profile with decay, error falling with
-- refinement; conservation with zero flux; production with decay reaching
-- p/a (and the exact per-vertex update at D = 0); implicit Euler stable and
-- monotone at 100x the explicit limit; clamps held exactly through
-- diffusion and growth; bad input refused.
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end
local function noop() end

-- the discretisation is checked exactly, so the solves go to 1e-12, not the default 1e-8
sprout.options { growth_mode = "exponential", poisson = 0.3, tolerance = 1e-12 }

-- 1. linear steady profile, clamps on opposite faces of a cube
do
  local m = sprout.cube { semidiameter = 1, divisions = 6 }
  local A = m:add_field("A")
  m:plus_org("A", m:face("x", "-"))
  m:minus_org("A", m:face("x", "+"))
  m:diffusion("A", 1)
  sprout.options { dt = 100 }
  for s = 1, 10 do m:step(noop) end
  local err = 0
  for i = 1, m:nvertices() do
    local x = m:position(i)
    err = math.max(err, math.abs(A[i] - (1 - x) / 2))
  end
  print(string.format("linear steady profile: max error %.3e", err))
  check(err <= 1e-9, "linear profile error " .. err)
end

-- 2. cosh profile with decay: c(-1) = 1, zero flux at x = +1, L = 2
local lambda = 0.5
local function cosh_err(div)
  local m = sprout.cube { semidiameter = 1, divisions = div }
  local A = m:add_field("A")
  m:plus_org("A", m:face("x", "-"))
  m:diffusion("A", lambda ^ 2)
  m:decay("A", 1)
  sprout.options { dt = 50 }
  for s = 1, 8 do m:step(noop) end
  local se, n, L = 0, m:nvertices(), 2
  local cosh = function(v) return (math.exp(v) + math.exp(-v)) / 2 end
  for i = 1, n do
    local x = m:position(i)
    local ex = cosh((L - (x + 1)) / lambda) / cosh(L / lambda)
    se = se + (A[i] - ex) ^ 2
  end
  return math.sqrt(se / n)
end
do
  local e4, e8, e16 = cosh_err(4), cosh_err(8), cosh_err(16)
  print(string.format("cosh profile: rms error %.3e, %.3e, %.3e at 4, 8, 16 divisions (orders %.2f, %.2f)",
    e4, e8, e16, math.log(e4 / e8, 2), math.log(e8 / e16, 2)))
  check(e8 < e4 and e16 < e8, "cosh error does not fall with refinement")
  check(math.log(e8 / e16, 2) > 1.7, "cosh error not ~second order")
end

-- integral of a field: sum over tets of V * mean of vertex values (= 1^T M c)
local function integral(m, A)
  local s = 0
  for e = 1, m:nelements() do
    local a, b, c, d = m:element(e)
    s = s + m:volume(e) * (A[a] + A[b] + A[c] + A[d]) / 4
  end
  return s
end

-- 3. conservation with zero flux, no decay, no production
do
  local m = sprout.sphere { radius = 1, resolution = 4 }
  local A = m:add_field("A")
  local seed = 12345
  for i = 1, #A do seed = (seed * 1103515245 + 12345) % 2147483648; A[i] = seed / 2147483648 end
  m:diffusion("A", 0.3)
  local I0 = integral(m, A)
  sprout.options { dt = 0.05 }
  for s = 1, 10 do m:step(noop) end
  local I1 = integral(m, A)
  print(string.format("conservation: relative change %.3e", math.abs(I1 - I0) / I0))
  check(math.abs(I1 - I0) <= 1e-12 * I0, "amount not conserved")
end

-- 4. production with decay reaches p/a; D = 0 is exact per vertex
do
  local m = sprout.cube { semidiameter = 1, divisions = 3 }
  local A, B = m:add_field("A"), m:add_field("B")
  m:diffusion("A", 0.1); m:decay("A", 2); m:production("A"):fill(3)
  m:decay("B", 2); m:production("B"):fill(3)
  sprout.options { dt = 0.1 }
  for s = 1, 5 do m:step(noop) end
  local exact = 1.5 * (1 - math.exp(-2 * 0.5))
  local eb = 0
  for i = 1, #B do eb = math.max(eb, math.abs(B[i] - exact)) end
  print(string.format("D = 0 exact update: max error %.3e", eb))
  check(eb <= 1e-14, "exact per-vertex update error " .. eb)
  sprout.options { dt = 5 }
  for s = 1, 10 do m:step(noop) end
  local ea = 0
  for i = 1, #A do ea = math.max(ea, math.abs(A[i] - 1.5)) end
  print(string.format("production/decay steady state p/a: max error %.3e", ea))
  check(ea <= 1e-9, "p/a not reached: " .. ea)
end

-- 5. stable and monotone at 100x the explicit limit
do
  local m = sprout.cube { semidiameter = 1, divisions = 8 }
  local A = m:add_field("A")
  local h = 2 / 8 -- cell size; shortest edge of the Kuhn cube mesh
  local D = 1
  local dt_explicit = h * h / (6 * D)
  m:plus_org("A", m:face("x", "-"))
  m:diffusion("A", D)
  sprout.options { dt = 100 * dt_explicit }
  local lo, hi, mono = 0, 1, true
  for s = 1, 5 do
    m:step(noop)
    -- layer means along x must decrease away from the source
    local sum, cnt = {}, {}
    for i = 1, #A do
      lo, hi = math.min(lo, A[i]), math.max(hi, A[i])
      local k = math.floor((m:position(i) + 1) / h + 0.5)
      sum[k] = (sum[k] or 0) + A[i]; cnt[k] = (cnt[k] or 0) + 1
    end
    for k = 1, 8 do if sum[k] / cnt[k] > sum[k - 1] / cnt[k - 1] + 1e-12 then mono = false end end
  end
  print(string.format("dt = 100 x explicit limit: values in [%.3e, %.6f], monotone: %s", lo, hi, tostring(mono)))
  check(lo >= -1e-12 and hi <= 1 + 1e-12, "over/undershoot")
  check(mono, "profile not monotone")
end

-- 6. clamps held exactly through diffusion and growth
do
  local m = sprout.cube { semidiameter = 1, divisions = 4 }
  local P = m:field("POL")
  local plus = m:plus_org("POL", m:face("x", "-"), 0.75)
  local minus = m:minus_org("POL", m:face("x", "+"), 0.125)
  m:diffusion("POL", 0.5)
  sprout.options { dt = 0.1 }
  -- a set-up phase (growth off while POL diffuses to its pattern), then growth
  for s = 1, 16 do
    m:step(function(m, t) if t >= 1 - 1e-9 then m:growth(1, nil, 0) end end)
  end
  local ok = true
  for _, i in ipairs(plus) do ok = ok and P[i] == 0.75 end
  for _, i in ipairs(minus) do ok = ok and P[i] == 0.125 end
  local lo, hi = { math.huge, math.huge, math.huge }, { -math.huge, -math.huge, -math.huge }
  for i = 1, m:nvertices() do
    local p = { m:position(i) }
    for k = 1, 3 do lo[k], hi[k] = math.min(lo[k], p[k]), math.max(hi[k], p[k]) end
  end
  local bx, by, bz = hi[1] - lo[1], hi[2] - lo[2], hi[3] - lo[3]
  print(string.format("clamps after the set-up phase and 6 growth steps: held exactly %s; box %.3f x %.3f x %.3f",
    tostring(ok), bx, by, bz))
  check(ok, "clamped values changed")
  -- growth along grad POL only: length x e^{0.6} = 1.82, cross-section nearly unchanged
  check(bx > 3.4 and by < 2.1 and bz < 2.1, "kpar along grad POL did not elongate the cube")
end

-- 6b. m:growth with KPAR2 left unset still sets KPER (regression: an ipairs
-- over {kpar, nil, kper} stopped at the nil)
do
  local m = sprout.cube { divisions = 2 }
  m:growth(0.5, nil, 0.25)
  check(m:field("KPER")[1] == 0.25 and m:field("KPAR")[1] == 0.5, "m:growth did not set KPER after a nil KPAR2")
end

-- 7. bad input
do
  local m = sprout.cube { divisions = 2 }
  local function expect(pat, f)
    local ok, err = pcall(f)
    check(not ok and tostring(err):find(pat), "expected error /" .. pat .. "/, got " .. tostring(err))
    if not ok then print("refused: " .. tostring(err)) end
  end
  m:add_field("A")
  expect("diffusion coefficient must be >= 0", function() m:diffusion("A", -1) end)
  expect("decay rate must be >= 0", function() m:decay("A", -0.5) end)
  expect("organiser for POL: the vertex set is empty", function() m:plus_org("POL", function(x) return x > 5 end) end)
  expect("diffusion%.lua:%d+: unknown morphogen 'NOPE'", function() m:diffusion("NOPE", 1) end)
end

if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
