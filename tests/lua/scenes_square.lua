-- fig09c-d against fig09a-b: the same linear gradient of isotropic growth
-- on a thin square sheet (prisms, growth in the plane only) and on the
-- cube, both run in full, measured the same way.
--   conformality: the ratio of the principal stretches, initial to final,
--     of each mid-surface triangle of the sheet / each surface triangle of
--     the cube's face z = +1, and of each lattice cell (the cell's
--     centre deformation gradient, from its four corners);
--   the sheet's final mid-surface against the exact answer, the
--     exponential map (x, y) -> (2/t) e^{t (x+1)/2} (cos ty/2, sin ty/2);
--   vorticity non-zero; residual strain rate far below the cube's;
--   no buckling: the mid-surface's deviation from its best plane.
local src = os.getenv("SPROUT_SOURCE_DIR") or "."
local failures = 0
local function check(c, msg) if not c then failures = failures + 1; io.stderr:write("FAIL: ", msg, "\n") end end

-- FIG09C_CELLS=n in the environment runs the sheet with --param cells=n
local function run(name, params)
  local dir = os.tmpname(); os.remove(dir)
  local model = sprout.run_model(src .. "/models/" .. name .. ".lua", { outdir = dir, quiet = true, params = params })
  os.execute("rm -rf '" .. dir .. "'")
  return model.mesh, model
end

local function sub(u, v) return { u[1] - v[1], u[2] - v[2], u[3] - v[3] } end
local function dot(u, v) return u[1] * v[1] + u[2] * v[2] + u[3] * v[3] end
local function mid(u, v) return { (u[1] + v[1]) / 2, (u[2] + v[2]) / 2, (u[3] + v[3]) / 2 } end

-- ratio (>= 1) of the principal stretches of the linear map taking the
-- initial vectors e1, e2 to the final f1, f2 (the deformation gradient in
-- the plane they span): the square roots of the eigenvalues of G^-1 H,
-- G and H the Gram matrices
local function stretch_ratio(e1, e2, f1, f2)
  local g11, g12, g22 = dot(e1, e1), dot(e1, e2), dot(e2, e2)
  local h11, h12, h22 = dot(f1, f1), dot(f1, f2), dot(f2, f2)
  local det = g11 * g22 - g12 * g12
  local i11, i12, i22 = g22 / det, -g12 / det, g11 / det
  local c11, c12 = i11 * h11 + i12 * h12, i11 * h12 + i12 * h22
  local c21, c22 = i12 * h11 + i22 * h12, i12 * h12 + i22 * h22
  local tr, d = c11 + c22, c11 * c22 - c12 * c21
  local disc = math.sqrt(math.max(0, tr * tr / 4 - d))
  return math.sqrt((tr / 2 + disc) / (tr / 2 - disc))
end
local function tri_ratio(A, B) -- three initial, three final points
  return stretch_ratio(sub(A[2], A[1]), sub(A[3], A[1]), sub(B[2], B[1]), sub(B[3], B[1]))
end
-- a lattice cell with corners 00, 10, 01, 11: the bilinear map's gradient
-- at the centre takes (P10 + P11 - P00 - P01)/2 and (P01 + P11 - P00 - P10)/2
local function cell_ratio(A, B)
  local function axes(P)
    local a, b = {}, {}
    for k = 1, 3 do
      a[k] = (P[2][k] + P[4][k] - P[1][k] - P[3][k]) / 2
      b[k] = (P[3][k] + P[4][k] - P[1][k] - P[2][k]) / 2
    end
    return a, b
  end
  local e1, e2 = axes(A)
  local f1, f2 = axes(B)
  return stretch_ratio(e1, e2, f1, f2)
end

local function summary(t)
  table.sort(t)
  local s = 0
  for _, v in ipairs(t) do s = s + v end
  return { median = t[math.ceil(#t / 2)], mean = s / #t, max = t[#t], n = #t }
end
local function fmt(s) return string.format("median %.3f mean %.3f max %.3f (%d)", s.median, s.mean, s.max, s.n) end

-- max and volume-weighted RMS of the Frobenius norm of a 9-number output
local function norms(m, name)
  local mx, s, V = 0, 0, 0
  for e = 1, m:nelements() do
    local v, q = { m:output(name, e) }, 0
    for k = 1, #v do q = q + v[k] * v[k] end
    local w = m:volume(e)
    mx, s, V = math.max(mx, math.sqrt(q)), s + w * q, V + w
  end
  return mx, math.sqrt(s / V)
end
-- the residual strain rate averaged (volume-weighted) over blocks of
-- side b of the initial square x, y in [-1, 1] (and z, for the cube): its
-- volume-weighted RMS, over the RMS |G|. Element to element the residual
-- of linear elements carries an O(h) oscillation (piecewise-constant
-- targets); the block mean keeps the field at scale b.
local function block_residual(m, b, dims)
  local acc, sg, V = {}, 0, 0
  for e = 1, m:nelements() do
    local c, cen = { m:element(e) }, { 0, 0, 0 }
    for k = 1, #c do
      local p = { m:initial_position(c[k]) }
      for d = 1, 3 do cen[d] = cen[d] + p[d] / #c end
    end
    local key = math.floor((cen[1] + 1) / b) .. "," .. math.floor((cen[2] + 1) / b)
      .. "," .. (dims == 3 and math.floor((cen[3] + 1) / b) or 0)
    local a = acc[key] or { v = 0, R = { 0, 0, 0, 0, 0, 0, 0, 0, 0 } }
    local v, R, G = m:volume(e), { m:output("residual_strain_rate", e) }, { m:output("specified_growth", e) }
    for k = 1, 9 do a.R[k], sg = a.R[k] + v * R[k], sg + v * G[k] ^ 2 end
    a.v, V = a.v + v, V + v
    acc[key] = a
  end
  local s = 0
  for _, a in pairs(acc) do
    for k = 1, 9 do s = s + a.v * (a.R[k] / a.v) ^ 2 end
  end
  return math.sqrt(s / sg)
end

-- volume-weighted RMS |vorticity| relative to the RMS |specified growth|
local function rel_vorticity(m)
  local sw, sg = 0, 0
  for e = 1, m:nelements() do
    local v, w, G = m:volume(e), { m:output("vorticity", e) }, { m:output("specified_growth", e) }
    local q = 0
    for k = 1, 9 do q = q + G[k] * G[k] end
    sw, sg = sw + v * (w[1] ^ 2 + w[2] ^ 2 + w[3] ^ 2), sg + v * q
  end
  return math.sqrt(sw / sg)
end

-- the sheet
local sheet = run("fig09c_sheet_linear_gradient", os.getenv("FIG09C_CELLS") and { cells = tonumber(os.getenv("FIG09C_CELLS")) } or nil)
local t = sheet:time()
local nv2 = sheet:nvertices() // 2
local n = math.floor(math.sqrt(nv2) + 0.5) - 1 -- cells per side (square lattice)
check((n + 1) ^ 2 == nv2 and sheet:nelements() == 2 * n * n, "the sheet is not the square lattice the test expects")
local function mid0(i) return mid({ sheet:initial_position(i) }, { sheet:initial_position(i + nv2) }) end
local function mid1(i) return mid({ sheet:position(i) }, { sheet:position(i + nv2) }) end

-- the normal growth rate is 0: G n n for n the mid-surface normal of every prism, at the last step
local gnn = 0
local tri_s = {}
for e = 1, sheet:nelements() do
  local c = { sheet:element(e) }
  local A, B = {}, {}
  for k = 1, 3 do A[k], B[k] = mid0(c[k]), mid1(c[k]) end
  tri_s[#tri_s + 1] = tri_ratio(A, B)
  local u, v = sub(B[2], B[1]), sub(B[3], B[1])
  local nrm = { u[2] * v[3] - u[3] * v[2], u[3] * v[1] - u[1] * v[3], u[1] * v[2] - u[2] * v[1] }
  local l = math.sqrt(dot(nrm, nrm))
  local G = { sheet:output("specified_growth", e) }
  local s = 0
  for i = 1, 3 do for j = 1, 3 do s = s + nrm[i] * G[3 * (i - 1) + j] * nrm[j] end end
  gnn = math.max(gnn, math.abs(s) / (l * l))
end
tri_s = summary(tri_s)
local cell_s = {}
for j = 0, n - 1 do
  for i = 0, n - 1 do
    local ids = { i + (n + 1) * j, i + 1 + (n + 1) * j, i + (n + 1) * (j + 1), i + 1 + (n + 1) * (j + 1) }
    local A, B = {}, {}
    for k = 1, 4 do A[k], B[k] = mid0(ids[k] + 1), mid1(ids[k] + 1) end
    cell_s[#cell_s + 1] = cell_ratio(A, B)
  end
end
cell_s = summary(cell_s)

-- the mid-surface against the exponential map, after the best rigid motion in the plane
local P, Q, pc, qc = {}, {}, { 0, 0 }, { 0, 0, 0 }
for i = 1, nv2 do
  local a, b = mid0(i), mid1(i)
  local r = (2 / t) * math.exp(t * (a[1] + 1) / 2)
  P[i], Q[i] = { r * math.cos(t * a[2] / 2), r * math.sin(t * a[2] / 2) }, b
  for k = 1, 2 do pc[k] = pc[k] + P[i][k] / nv2 end
  for k = 1, 3 do qc[k] = qc[k] + b[k] / nv2 end
end
local sc, ss = 0, 0
for i = 1, nv2 do
  local px, py, qx, qy = P[i][1] - pc[1], P[i][2] - pc[2], Q[i][1] - qc[1], Q[i][2] - qc[2]
  sc, ss = sc + qx * px + qy * py, ss + qx * py - qy * px
end
local th = math.atan(ss, sc)
local shape_err, size = 0, 0
for i = 1, nv2 do
  local qx, qy = Q[i][1] - qc[1], Q[i][2] - qc[2]
  local rx, ry = math.cos(th) * qx - math.sin(th) * qy, math.sin(th) * qx + math.cos(th) * qy
  shape_err = math.max(shape_err, math.sqrt((rx - P[i][1] + pc[1]) ^ 2 + (ry - P[i][2] + pc[2]) ^ 2))
  size = math.max(size, math.sqrt((P[i][1] - pc[1]) ^ 2 + (P[i][2] - pc[2]) ^ 2))
end

-- flatness: largest distance of the mid-surface from its least-squares plane
-- (through the centroid, normal = the eigenvector of the smallest eigenvalue
-- of the scatter matrix, by inverse iteration), initial and final
local function plane_dev(pts)
  local c = { 0, 0, 0 }
  for _, p in ipairs(pts) do for k = 1, 3 do c[k] = c[k] + p[k] / #pts end end
  local S = { { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } }
  for _, p in ipairs(pts) do
    for a = 1, 3 do for b = 1, 3 do S[a][b] = S[a][b] + (p[a] - c[a]) * (p[b] - c[b]) end end
  end
  -- the scatter is nearly singular along the normal: solve S x = v a few times
  local v = { 0, 0, 1 }
  for _ = 1, 20 do
    local a = S
    local d = a[1][1] * (a[2][2] * a[3][3] - a[2][3] * a[3][2]) - a[1][2] * (a[2][1] * a[3][3] - a[2][3] * a[3][1])
      + a[1][3] * (a[2][1] * a[3][2] - a[2][2] * a[3][1])
    local x = {}
    for k = 1, 3 do
      local M = { { a[1][1], a[1][2], a[1][3] }, { a[2][1], a[2][2], a[2][3] }, { a[3][1], a[3][2], a[3][3] } }
      for r = 1, 3 do M[r][k] = v[r] end
      x[k] = (M[1][1] * (M[2][2] * M[3][3] - M[2][3] * M[3][2]) - M[1][2] * (M[2][1] * M[3][3] - M[2][3] * M[3][1])
        + M[1][3] * (M[2][1] * M[3][2] - M[2][2] * M[3][1])) / d
    end
    local l = math.sqrt(dot(x, x))
    v = { x[1] / l, x[2] / l, x[3] / l }
  end
  local dev = 0
  for _, p in ipairs(pts) do dev = math.max(dev, math.abs(dot(sub(p, c), v))) end
  if v[3] < 0 then v = { -v[1], -v[2], -v[3] } end
  return dev, v
end
local m0, m1 = {}, {}
for i = 1, nv2 do m0[i], m1[i] = mid0(i), mid1(i) end
local flat0, flat1 = plane_dev(m0), plane_dev(m1)
local rmax_s, rrms_s = norms(sheet, "residual_strain_rate")
local gmax_s, grms_s = norms(sheet, "specified_growth")
local w_s = rel_vorticity(sheet)
local rblk_s = block_residual(sheet, 0.25, 2)

-- the frame: r = p x q from the outputs, G r.r (the rate through the
-- thickness) and r against the normal of the mid-surface's plane
local grr, rn = 0, 1
local nplane = select(2, plane_dev(m1))
for e = 1, sheet:nelements() do
  local p, q, G = { sheet:output("polarity", e) }, { sheet:output("polarity2", e) }, { sheet:output("specified_growth", e) }
  local r = { p[2] * q[3] - p[3] * q[2], p[3] * q[1] - p[1] * q[3], p[1] * q[2] - p[2] * q[1] }
  local s2, gn = 0, 0
  for i = 1, 3 do for j = 1, 3 do s2, gn = s2 + r[i] * G[3 * (i - 1) + j] * r[j], gn + G[3 * (i - 1) + j] ^ 2 end end
  grr = math.max(grr, math.abs(s2) / math.sqrt(gn))
  rn = math.min(rn, math.abs(dot(r, nplane)))
end

-- vorticity about the normal against the exponential map's: the rotation
-- at initial (x0, y0) is t y0/2, so over the last step the increment
-- grad u = e^{g dt} R(dt y0/2) - I and its skew part over dt (the output)
-- is w = e^{g dt} sin(dt y0/2)/dt, g = (x0 + 1)/2 (-> y0/2 as dt -> 0).
-- Least-squares fit of the output to a + b w, volume-weighted
local dt = sheet:time() / sheet:stepnum()
local S = { 0, 0, 0, 0, 0, 0 } -- sum v, v s, v s^2, v w, v s w, v w^2
for e = 1, sheet:nelements() do
  local c, x0, y0 = { sheet:element(e) }, 0, 0
  for k = 1, 6 do
    local a, b = sheet:initial_position(c[k])
    x0, y0 = x0 + a / 6, y0 + b / 6
  end
  local v, w = sheet:volume(e), dot({ sheet:output("vorticity", e) }, nplane)
  local x = math.exp((x0 + 1) / 2 * dt) * math.sin(dt * y0 / 2) / dt
  S[1], S[2], S[3], S[4], S[5], S[6] = S[1] + v, S[2] + v * x, S[3] + v * x * x, S[4] + v * w, S[5] + v * x * w, S[6] + v * w * w
end
local wb = (S[1] * S[5] - S[2] * S[4]) / (S[1] * S[3] - S[2] ^ 2)
local wa = (S[4] - wb * S[2]) / S[1]
local wfit = math.sqrt(math.max(0, (S[6] - 2 * wa * S[4] - 2 * wb * S[5] + wa * wa * S[1] + 2 * wa * wb * S[2] + wb * wb * S[3]) / S[1]))
local wrms = math.sqrt(S[6] / S[1])

-- the cube: surface triangles and lattice cells of the face z = +1
local cube = run("fig09a_cube_linear_gradient")
local ctri, ccell = {}, {}
local faces4 = { { 1, 2, 3 }, { 1, 2, 4 }, { 1, 3, 4 }, { 2, 3, 4 } }
local function on_top(p) return math.abs(p[3] - 1) < 1e-12 end
for e = 1, cube:nelements() do
  local c = { cube:element(e) }
  for _, f in ipairs(faces4) do
    local A, B = {}, {}
    for k = 1, 3 do A[k], B[k] = { cube:initial_position(c[f[k]]) }, { cube:position(c[f[k]]) } end
    if on_top(A[1]) and on_top(A[2]) and on_top(A[3]) then ctri[#ctri + 1] = tri_ratio(A, B) end
  end
end
local lattice, h = {}, nil
for i = 1, cube:nvertices() do
  local p = { cube:initial_position(i) }
  if on_top(p) then lattice[#lattice + 1] = { p, i } end
end
local nc = math.floor(math.sqrt(#lattice) + 0.5) - 1
h = 2 / nc
local at = {}
for _, L in ipairs(lattice) do
  local ix, iy = math.floor((L[1][1] + 1) / h + 0.5), math.floor((L[1][2] + 1) / h + 0.5)
  at[ix + (nc + 1) * iy] = L[2]
end
for j = 0, nc - 1 do
  for i = 0, nc - 1 do
    local ids = { at[i + (nc + 1) * j], at[i + 1 + (nc + 1) * j], at[i + (nc + 1) * (j + 1)], at[i + 1 + (nc + 1) * (j + 1)] }
    local A, B = {}, {}
    for k = 1, 4 do A[k], B[k] = { cube:initial_position(ids[k]) }, { cube:position(ids[k]) } end
    ccell[#ccell + 1] = cell_ratio(A, B)
  end
end
ctri, ccell = summary(ctri), summary(ccell)
local rmax_c, rrms_c = norms(cube, "residual_strain_rate")
local gmax_c, grms_c = norms(cube, "specified_growth")
local w_c = rel_vorticity(cube)
local rblk_c = block_residual(cube, 0.25, 3)

print(string.format("sheet (%d x %d cells, t = %g): mid-surface triangle stretch ratio %s; lattice cell %s", n, n, t, fmt(tri_s), fmt(cell_s)))
print(string.format("cube  (face z = 1, %d x %d cells):  surface triangle stretch ratio %s; lattice cell %s", nc, nc, fmt(ctri), fmt(ccell)))
print(string.format("sheet mid-surface vs the exponential map: max distance %.4f (%.2f%% of the radius %.3f)", shape_err, 100 * shape_err / size, size))
print(string.format("sheet: max |G n.n| %.2e; mid-surface off its plane: initial %.4f, final %.4f", gnn, flat0, flat1))
print(string.format("residual strain rate / specified rate: sheet max %.4f RMS %.4f; cube max %.4f RMS %.4f",
  rmax_s / gmax_s, rrms_s / grms_s, rmax_c / gmax_c, rrms_c / grms_c))
print(string.format("residual strain rate averaged over blocks of side 0.25 (initial), RMS / RMS |G|: sheet %.4f, cube %.4f", rblk_s, rblk_c))
print(string.format("sheet frame: max |G r.r| / |G| %.2e; least |r . plane normal| %.5f", grr, rn))
print(string.format("RMS |vorticity| / RMS |G|: sheet %.3f, cube %.3f; sheet vorticity about the normal = %.4f + %.4f x the exact, misfit RMS %.4f of RMS %.4f",
  w_s, w_c, wa, wb, wfit, wrms))

-- measured (sheet 32 x 32 cells, cube 8 divisions): triangle ratio median
-- 1.047 / 1.186, lattice cell median 1.009 / 1.204, max 1.032 / 1.311;
-- shape 2.2% off the exponential map; plane deviation 0.0094 -> 0.034;
-- residual max 0.035 / 0.168, RMS 0.019 / 0.082, block RMS 0.0021 / 0.056;
-- vorticity 0.27 / 0.26, slope 0.98 of the exact, misfit 0.007
check(tri_s.median < 1.08 and ctri.median > 1.12, "triangle stretch ratios: sheet should be near 1, the cube's not")
check(cell_s.median < 1.03 and cell_s.max < 1.08, "the sheet's lattice cells should keep their angles")
check(ccell.median > 1.12 and ccell.max > 1.25, "the cube's face cells should distort")
check(shape_err < 0.04 * size, "the sheet should be the exponential map")
-- (the outputs are kept in single precision: G r.r is 0 to their rounding, 2^-24 relative)
check(grr < 8 * 2 ^ -24 and rn > 0.99, "the growth frame's normal should be the sheet's, with rate 0 along it")
check(flat1 < 5 * flat0, "the sheet should stay flat (no buckling)")
check(rmax_s / gmax_s < 0.4 * rmax_c / gmax_c and rrms_s / grms_s < 0.4 * rrms_c / grms_c,
  "the sheet's residual strain should be far below the cube's")
check(rblk_s < 0.005 and rblk_s < 0.1 * rblk_c, "the sheet's block-averaged residual should be negligible")
check(w_s > 0.1, "the sheet's vorticity should be non-zero")
check(math.abs(wb - 1) < 0.05 and wfit < 0.05 * wrms, "the sheet's vorticity should be the exponential map's")
if failures > 0 then error(failures .. " check(s) failed") end
print("all checks passed")
