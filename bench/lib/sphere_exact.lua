-- bench/lib/sphere_exact.lua: the exact first-step answer of the isotropic
-- sphere scenes (fig06a-c) and the error of a computed one, shared by the
-- benchmarks that chart error against time (speed_accuracy.lua,
-- amg_chart.lua). local E = dofile(SRC .. "/bench/lib/sphere_exact.lua")
local M = {}

-- exact radial displacement rate for eigenstrain rate h(r) (isotropic):
-- u = ((1+nu)/(1-nu)) I(r)/r^2 + (2(1-2nu)/(1-nu)) I(1) r, I(r) = int_0^r h s^2 ds;
-- I tabulated by the trapezoid rule on a fine grid, interpolated linearly
function M.exact_u(h, nu)
  local N = 20000
  local I = { [0] = 0 }
  for k = 1, N do
    local a, b = (k - 1) / N, k / N
    I[k] = I[k - 1] + 0.5 * (h(a) * a * a + h(b) * b * b) / N
  end
  local function Ir(r)
    local s = math.min(r, 1) * N
    local k = math.min(math.floor(s), N - 1)
    return I[k] + (s - k) * (I[k + 1] - I[k])
  end
  return function(r)
    if r == 0 then return 0 end
    return (1 + nu) / (1 - nu) * Ir(r) / (r * r) + 2 * (1 - 2 * nu) / (1 - nu) * Ir(1) * r
  end
end

-- relative RMS of u_fe - u_exact after removing its least-squares rigid motion
function M.error_of(m, ufe, uex)
  local n = m:nvertices()
  local e, X = {}, {}
  local mean = { 0, 0, 0 }
  for i = 1, n do
    local x, y, z = m:initial_position(i)
    local r = math.sqrt(x * x + y * y + z * z)
    local s = r > 0 and uex(r) / r or 0
    local u = ufe[i]
    e[i] = { u[1] - s * x, u[2] - s * y, u[3] - s * z }
    X[i] = { x, y, z }
    for k = 1, 3 do mean[k] = mean[k] + e[i][k] / n end
  end
  local J = { 0, 0, 0, 0, 0, 0, 0, 0, 0 }
  local b = { 0, 0, 0 }
  for i = 1, n do
    local r, v = X[i], { e[i][1] - mean[1], e[i][2] - mean[2], e[i][3] - mean[3] }
    local rr = r[1] ^ 2 + r[2] ^ 2 + r[3] ^ 2
    for p = 1, 3 do for q = 1, 3 do J[3 * (p - 1) + q] = J[3 * (p - 1) + q] + (p == q and rr or 0) - r[p] * r[q] end end
    b[1] = b[1] + r[2] * v[3] - r[3] * v[2]
    b[2] = b[2] + r[3] * v[1] - r[1] * v[3]
    b[3] = b[3] + r[1] * v[2] - r[2] * v[1]
  end
  local function det(A) return A[1] * (A[5] * A[9] - A[6] * A[8]) - A[2] * (A[4] * A[9] - A[6] * A[7]) + A[3] * (A[4] * A[8] - A[5] * A[7]) end
  local D, w = det(J), {}
  for k = 1, 3 do
    local A = { table.unpack(J) }
    for p = 1, 3 do A[3 * (p - 1) + k] = b[p] end
    w[k] = det(A) / D
  end
  local se, umax = 0, 0
  for i = 1, n do
    local r = X[i]
    local rot = { w[2] * r[3] - w[3] * r[2], w[3] * r[1] - w[1] * r[3], w[1] * r[2] - w[2] * r[1] }
    for k = 1, 3 do se = se + (e[i][k] - mean[k] - rot[k]) ^ 2 end
    local rad = math.sqrt(r[1] ^ 2 + r[2] ^ 2 + r[3] ^ 2)
    umax = math.max(umax, math.abs(uex(rad)))
  end
  return math.sqrt(se / n) / umax
end

function M.set_growth(m, g)
  local X, Y, Z = m:initial_coords()
  local KP, KP2, KR = m:field("KPAR"), m:field("KPAR2"), m:field("KPER")
  for i = 1, #X do
    local v = g(math.sqrt(X[i] ^ 2 + Y[i] ^ 2 + Z[i] ^ 2))
    KP[i], KP2[i], KR[i] = v, v, v
  end
end


return M
