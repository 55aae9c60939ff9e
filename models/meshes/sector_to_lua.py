"""Write the sector mesh ball24_sector.msh (Gmsh ASCII 2.2, made by gmsh
from ball24_sector.geo) as a Lua block into the models that grow on the
24-fold ball, between the lines

    -- BEGIN ball24 (models/meshes/sector_to_lua.py)
    -- END ball24

The block defines `local function ball24()`, which turns 24 copies of the
sector about z by 15 k degrees and joins them into one mesh: the vertices
on the axis are shared by every copy, and each vertex of the sector's far
cut face is the next copy's image of a near-face vertex (found here, and
written into the block as pairs).

usage: python3 sector_to_lua.py update MODEL.lua ...   rewrite the blocks
       python3 sector_to_lua.py check MODEL.lua ...    exit 1 if a block differs

Standard library only; no gmsh needed."""
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
MSH = os.path.join(HERE, "ball24_sector.msh")
SECTORS = 24
BEGIN = "-- BEGIN ball24 (models/meshes/sector_to_lua.py)"
END = "-- END ball24"
TOL = 1e-9  # a vertex this close to the axis / a cut plane lies on it


def read_msh22(path):
    """Nodes (in file order) and the 4-node tetrahedra, 0-based."""
    with open(path) as f:
        lines = f.read().split("\n")
    if lines[:2] != ["$MeshFormat", "2.2 0 8"]:
        sys.exit("%s:1: not a Gmsh ASCII 2.2 file" % path)
    i = lines.index("$Nodes")
    n = int(lines[i + 1])
    index, pts = {}, []
    for k in range(n):
        f = lines[i + 2 + k].split()
        index[int(f[0])] = k
        pts.append([float(x) for x in f[1:4]])
    i = lines.index("$Elements")
    tets = []
    for k in range(int(lines[i + 1])):
        f = [int(x) for x in lines[i + 2 + k].split()]
        if f[1] == 4:
            nt = f[2]
            tets.append([index[v] for v in f[3 + nt:7 + nt]])
        else:
            sys.exit("%s:%d: element %d has type %d, expected only tetrahedra (4)" % (path, i + 3 + k, f[0], f[1]))
    return pts, tets


def sector():
    pts, tets = read_msh22(MSH)
    a = 2 * math.pi / SECTORS
    c, s = math.cos(a), math.sin(a)
    axis, near, far = [], [], []
    for i, p in enumerate(pts):
        if math.hypot(p[0], p[1]) < TOL:
            p[0] = p[1] = 0.0  # exactly on the axis, so that every copy shares it
            axis.append(i)
        elif abs(p[1]) < TOL and p[0] > 0:
            near.append(i)
        elif abs(-s * p[0] + c * p[1]) < TOL:
            far.append(i)
    pairs = []
    for i in far:
        p = pts[i]
        best = min(near, key=lambda j: math.dist(p, (c * pts[j][0] - s * pts[j][1], s * pts[j][0] + c * pts[j][1], pts[j][2])))
        q = pts[best]
        d = math.dist(p, (c * q[0] - s * q[1], s * q[0] + c * q[1], q[2]))
        if d > TOL:
            sys.exit("%s: vertex %d on the far cut face is %.3g from the nearest turned near-face vertex: "
                     "the cut faces are not meshed alike" % (MSH, i + 1, d))
        pairs.append((i, best))
    if len(far) != len(near) or len({j for _, j in pairs}) != len(near):
        sys.exit("%s: %d near-face and %d far-face vertices do not pair up" % (MSH, len(near), len(far)))
    for e, t in enumerate(tets):
        u, v, w = ([pts[t[k]][r] - pts[t[0]][r] for r in range(3)] for k in (1, 2, 3))
        det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0])
        if det <= 0:
            sys.exit("%s: tetrahedron %d is inverted or flat (6 x volume %g)" % (MSH, e + 1, det))
    return pts, tets, axis, pairs


def wrap(items, width=100, indent="    "):
    out, line = [], indent
    for it in items:
        if len(line) + len(it) + 2 > width:
            out.append(line.rstrip())
            line = indent
        line += it + ", "
    out.append(line.rstrip())
    return "\n".join(out)


def block():
    pts, tets, axis, pairs = sector()
    num = lambda x: "%.17g" % x
    return "\n".join([
        BEGIN,
        "-- The unit ball as 24 copies of one sector (azimuth 0 to 15 degrees) of a",
        "-- gmsh mesh, models/meshes/ball24_sector.msh (%d vertices, %d tetrahedra;" % (len(pts), len(tets)),
        "-- models/meshes/README.md). Written by models/meshes/sector_to_lua.py:",
        "-- edit the script, not this block.",
        "local function ball24()",
        "  local X = { -- x, y, z of the sector's vertices",
        wrap([num(x) for p in pts for x in p]),
        "  }",
        "  local T = { -- its tetrahedra, 1-based",
        wrap([str(v + 1) for t in tets for v in t]),
        "  }",
        "  local AXIS = { -- its vertices on the z axis, shared by every copy",
        wrap([str(i + 1) for i in axis]),
        "  }",
        "  local FAR = { -- pairs i, j: vertex i (far cut face) is near-face vertex j of the next copy",
        wrap([str(v + 1) for pr in pairs for v in pr]),
        "  }",
        "  local N, nv = %d, #X // 3" % SECTORS,
        "  local onaxis, far = {}, {}",
        "  for _, i in ipairs(AXIS) do onaxis[i] = true end",
        "  for k = 1, #FAR, 2 do far[FAR[k]] = FAR[k + 1] end",
        "  local xyz, tets, id, n = {}, {}, {}, 0",
        "  for k = 0, N - 1 do -- copy k: the sector turned by 360 k / N degrees",
        "    local c, s = math.cos(2 * math.pi * k / N), math.sin(2 * math.pi * k / N)",
        "    id[k] = {}",
        "    for i = 1, nv do",
        "      if onaxis[i] and k > 0 then",
        "        id[k][i] = id[0][i]",
        "      elseif not far[i] then",
        "        local x, y, z = X[3 * i - 2], X[3 * i - 1], X[3 * i]",
        "        n = n + 1",
        "        xyz[3 * n - 2], xyz[3 * n - 1], xyz[3 * n] = c * x - s * y, s * x + c * y, z",
        "        id[k][i] = n",
        "      end",
        "    end",
        "  end",
        "  for k = 0, N - 1 do",
        "    for i, j in pairs(far) do id[k][i] = id[(k + 1) % N][j] end",
        "    for e = 1, #T do tets[#tets + 1] = id[k][T[e]] end",
        "  end",
        "  return sprout.mesh_from_arrays(xyz, tets)",
        "end",
        END,
    ]) + "\n"


def split(path):
    with open(path) as f:
        text = f.read()
    b, e = text.find(BEGIN + "\n"), text.find(END + "\n")
    if b < 0 or e < b:
        sys.exit("%s: no block between '%s' and '%s'" % (path, BEGIN, END))
    return text[:b], text[b:e + len(END) + 1], text[e + len(END) + 1:]


def main(argv):
    if len(argv) < 3 or argv[1] not in ("update", "check"):
        sys.exit(__doc__)
    new, bad = block(), 0
    for path in argv[2:]:
        head, old, tail = split(path)
        if argv[1] == "update":
            if old != new:
                with open(path, "w") as f:
                    f.write(head + new + tail)
                print("%s: block rewritten" % path)
        elif old != new:
            print("%s: the ball24 block differs from what %s gives (run: python3 %s update %s)"
                  % (path, os.path.relpath(MSH), os.path.relpath(__file__), path))
            bad += 1
    if bad:
        sys.exit(1)


if __name__ == "__main__":
    main(sys.argv)
