-- Option matrix_storage = symmetric keeps the elastic matrix's blocks on
-- and above the diagonal only: the same matrix, so runs agree with the full
-- storage's (to the bit with this build's kernels; the check allows
-- round-off, which a compiler contracting the products differently could
-- bring), with the
-- same CG iterations, on every solver path (stale Cholesky, AMG, direct),
-- for tetrahedra and prisms, with pinned dofs, polarity and retained
-- residual strain; and the solver's memory is smaller by about the share
-- of the blocks below the diagonal.
local failures = 0
local function check(c, msg)
  if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end
end

local function rule(m)
  local X, Y, Z = m:coords()
  local P, KP, KR = m:field("POL"), m:field("KPAR"), m:field("KPER")
  for i = 1, #X do
    P[i] = X[i] + 0.3 * Z[i]
    KP[i] = 0.4 + 0.2 * Y[i]
    KR[i] = 0.1
  end
end

local function run(make, storage, opts, steps)
  local o = { dt = 0.1, poisson = 0.3, retention = 0.5, matrix_storage = storage }
  for k, v in pairs(opts) do o[k] = v end
  sprout.options(o)
  local m = make()
  local its, mib = {}, 0
  for _ = 1, steps do
    m:step(rule)
    local st = m:stats()
    its[#its + 1] = st.iterations
    mib = st.solver_mib
  end
  return m, its, mib
end

local cases = {
  { "sphere, stale Cholesky", function() return sprout.sphere { radius = 1, resolution = 5 } end,
    { solver = "stale", preconditioner = "cholesky" } },
  { "sphere, AMG", function() return sprout.sphere { radius = 1, resolution = 5 } end,
    { solver = "stale", preconditioner = "amg" } },
  { "cube, direct", function() return sprout.cube { semidiameter = 1, divisions = 3 } end,
    { solver = "direct" } },
  { "disc of prisms, stale", function() return sprout.disc { radius = 1, thickness = 0.1, resolution = 4 } end,
    { solver = "stale", preconditioner = "auto" } },
}
for _, c in ipairs(cases) do
  local name, make, opts = c[1], c[2], c[3]
  local a, ia, ma = run(make, "full", opts, 3)
  local b, ib, mb = run(make, "symmetric", opts, 3)
  local d, ext = 0, 0
  for i = 1, a:nvertices() do
    local p, q = { a:position(i) }, { b:position(i) }
    for k = 1, 3 do
      d = math.max(d, math.abs(p[k] - q[k]))
      ext = math.max(ext, math.abs(p[k]))
    end
  end
  local same_its = table.concat(ia, ",") == table.concat(ib, ",")
  print(string.format("%-24s max position difference %.2e (extent %.2f), iterations %s / %s, solver %.2f / %.2f MiB",
    name, d, ext, table.concat(ia, ","), table.concat(ib, ","), ma, mb))
  check(d <= 1e-10 * ext, name .. ": positions differ by " .. d)
  check(same_its, name .. ": iterations differ")
  -- the values: (nnzb + nv) / 2 of nnzb blocks, plus a slot per block
  check(mb < ma, name .. ": symmetric storage did not make the solver smaller")
end
-- symmetric storage's products give the same bits on one thread as on two
-- (a mesh large enough for the parallel loops)
local big = function() return sprout.sphere { radius = 1, resolution = 9 } end
local t1 = run(big, "symmetric", { solver = "stale", preconditioner = "amg", threads = 1 }, 2)
local t2 = run(big, "symmetric", { solver = "stale", preconditioner = "amg", threads = 2 }, 2)
local same = true
for i = 1, t1:nvertices() do
  local p, q = { t1:position(i) }, { t2:position(i) }
  same = same and p[1] == q[1] and p[2] == q[2] and p[3] == q[3]
end
print(string.format("symmetric storage, %d vertices: one thread and two give %s positions",
  t1:nvertices(), same and "the same" or "DIFFERENT"))
check(same, "symmetric storage: one thread and two differ")
sprout.options { matrix_storage = "full", retention = 0, solver = "stale", preconditioner = "auto",
                 threads = 0 }
local ok, err = pcall(sprout.options, { matrix_storage = "upper" })
check(not ok and tostring(err):find("full|symmetric", 1, true), "bad value not refused: " .. tostring(err))
if failures > 0 then error(failures .. " check(s) failed") end
