"""Scene-fidelity checks of the sheets, the cylinder, the leaves, the
outgrowth and the egg (fig13c kper, fig16e-k, fig17, fig10d-f).

Each scene's model is run in full with `sprout run`, the last stage is read
with tests/scenes/vtu.py (no sprout code) and its shape is measured here
against what the paper's figure shows. Every measured value is printed;
the bounds beside the checks say what each figure needs and are set with a
margin from the measured values in docs/scenes.md.

Usage: python3 check_fig16.py SPROUT_EXE SOURCE_DIR WORK_DIR [SCENE ...]
(SCENE: a model name without .lua; default all; SCENE=DIR measures the
last stage already in DIR instead of running the model).
"""
import math
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtu  # noqa: E402

FAILURES = []


def check(cond, msg):
    if not cond:
        FAILURES.append(msg)
        print("FAIL: " + msg)
    return cond


def run_model(exe, src, work, name, out=None):
    t0 = time.time()
    if out is None:
        out = os.path.join(work, name)
        shutil.rmtree(out, ignore_errors=True)
        r = subprocess.run([exe, "run", os.path.join(src, "models", name + ".lua"), "-o", out],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
        if r.returncode != 0:
            raise RuntimeError("%s: sprout run failed (%d):\n%s" % (name, r.returncode, r.stdout[-2000:]))
    secs = time.time() - t0
    stages = sorted(f for f in os.listdir(out) if f.endswith(".vtu"))
    if not stages:
        raise RuntimeError("%s: no stage written in %s" % (name, out))
    st = vtu.Stage(os.path.join(out, stages[-1]))
    st.outdir = out
    print("%s: %s, t = %.3g, %d vertices, %d cells, run %.1f s"
          % (name, stages[-1], st.time, len(st.points), len(st.cells), secs))
    return st


def fmt(vals, f="%.2f"):
    return " ".join(f % v for v in vals)


# ---- fig16f: a solid cylinder along grad POL2 --------------------------------

def cylinder(st):
    faces = st.boundary_faces()
    fr = vtu.frame(st.points)
    xs = [p[0] for p in st.points]
    lo, L = min(xs), max(xs) - min(xs)
    # sections of the surface by the planes x = const at 5%, 10%, ... 95% of the length
    ratios, cen, diam = [], [], []
    for b in range(19):
        f = 0.05 * (b + 1)
        cut = vtu.section(st.points, faces, 0, lo + f * L)
        cy = sum(p[1] for p in cut) / len(cut)
        cz = sum(p[2] for p in cut) / len(cut)
        cen.append((f * L, cy, cz))
        if 0.2 <= f <= 0.8 + 1e-9:  # the shaft: the rounded ends left out
            ratios.append(vtu.ring_aspect([(p[1], p[2]) for p in cut]))
            diam.append(2 * sum(math.hypot(p[1] - cy, p[2] - cz) for p in cut) / len(cut))
    d = sum(diam) / len(diam)
    dev = vtu.line_deviation(cen)
    print("fig16f: length %.2f, mean diameter of the shaft %.2f (length / diameter %.1f); cross-section aspect at "
          "20%%, 25%%, ... 80%% of the length %s (max %.3f); centreline (section centroids at 5-95%%) max deviation "
          "from its straight line %.3f (%.3f of the diameter)"
          % (L, d, L / d, fmt(ratios, "%.3f"), max(ratios), dev, dev / d))
    check(L / d > 13, "fig16f: not a long cylinder (length / diameter %.1f <= 13)" % (L / d))
    check(abs(fr.axes[0][0]) > 0.99, "fig16f: the long axis is not along grad POL2 (x)")
    check(max(ratios) < 1.25, "fig16f: the cross-section is not round (aspect %.3f >= 1.25)" % max(ratios))
    check(dev / d < 0.12, "fig16f: the centreline is not straight (deviation %.3f of the diameter >= 0.12)" % (dev / d))


# ---- sheets: fig13c kper, fig16e (discs), fig16g (oval) -----------------------

def sheet(st, label):
    pts = [st.points[i] for i in st.boundary_vertices()]
    fr = vtu.frame(pts)
    W = fr.length[0]
    q = [fr.coords(p) for p in pts]
    # the outline: the farthest boundary point in each of 72 angular sectors of the plane
    rim = vtu.outline(q, 72)
    _, _, rough = vtu.ellipse_fit(rim)
    # thickness: the normal extent of the boundary points in cells of a square grid
    # over the plane, the median over the cells within 0.6 of the outline's radius
    inner, edge = vtu.sheet_thickness(q, rim)
    print("%s: extents %.2f %.2f %.2f (thickness / width %.3f); normal (%.3f, %.3f, %.3f); "
          "median thickness inside 0.6 of the outline %.2f (/ width %.3f), at 0.8-0.95 of it %.2f (rim / inside %.2f); "
          "outline: RMS deviation from the best-fit ellipse %.4f of its mean radius"
          % (label, fr.length[0], fr.length[1], fr.length[2], fr.length[2] / W, fr.axes[2][0], fr.axes[2][1],
             fr.axes[2][2], inner, inner / W, edge, edge / inner, rough))
    return fr, W, inner, edge, rough


def check_disc(st, label):
    fr, W, inner, edge, rough = sheet(st, label)
    check(fr.length[1] / fr.length[0] > 0.96, "%s: the sheet is not round" % label)
    check(abs(fr.axes[2][2]) > 0.99, "%s: the sheet is not horizontal (in the midplane)" % label)
    check(inner / W < 0.09, "%s: not a thin sheet (thickness inside / width %.3f >= 0.09)" % (label, inner / W))
    check(fr.length[2] / W < 0.12, "%s: not a thin sheet (thickness / width %.3f >= 0.12)" % (label, fr.length[2] / W))
    check(edge / inner < 1.1, "%s: the rim is a thick bead (rim / inside %.2f >= 1.1)" % (label, edge / inner))
    check(rough < 0.012, "%s: the outline is not a smooth circle (RMS deviation %.4f >= 0.012)" % (label, rough))


def midplane_frames(st, fr, inside=0.6):
    """Over the elements whose centroid lies within `inside` of the sheet's
    extents (an ellipse in its plane): the volume mean of the specified
    growth rate along the normal, and the angles between each element's
    polarity and the normal for the elements spanning the mid-surface (the
    frame's c = 0: vertices on both sides, or on it)."""
    ha, hb = fr.length[0] / 2, fr.length[1] / 2
    n = fr.axes[2]
    G, P, V = st.cell_data["specified_growth"], st.cell_data["polarity"], st.cell_data["volume"]
    rate, vol, tilt = 0.0, 0.0, []
    for e, cell in enumerate(st.cells):
        q = [fr.coords(st.points[i]) for i in cell]
        a = sum(x[0] for x in q) / len(q)
        b = sum(x[1] for x in q) / len(q)
        if (a / ha) ** 2 + (b / hb) ** 2 >= inside ** 2:
            continue
        g = G[e]
        rate += V[e] * sum(n[i] * g[3 * i + j] * n[j] for i in range(3) for j in range(3))
        vol += V[e]
        if min(x[2] for x in q) <= 0 <= max(x[2] for x in q):
            pe = P[e]
            c = abs(sum(pe[k] * n[k] for k in range(3))) / max(1e-300, math.sqrt(sum(x * x for x in pe)))
            tilt.append(math.degrees(math.acos(min(1.0, c))))
    tilt.sort()
    return rate / vol, tilt


def rim_warp(q, nb=72):
    """Out-of-plane warp of a sheet's rim: in each of nb angular sectors of
    the plane, the mid-height of the boundary points beyond 0.85 of the
    sector's outline radius; returns the RMS of that mid-line about its
    mean, the median rim thickness of the sectors, and the harmonics
    k = 1..8 of the mid-line (vtu.harmonics)."""
    sect = [int((math.atan2(b, a) + math.pi) / (2 * math.pi) * nb) % nb for a, b, c in q]
    R = [0.0] * nb
    for (a, b, c), s in zip(q, sect):
        R[s] = max(R[s], math.hypot(a, b))
    lo, hi = [math.inf] * nb, [-math.inf] * nb
    for (a, b, c), s in zip(q, sect):
        if math.hypot(a, b) > 0.85 * R[s]:
            lo[s], hi[s] = min(lo[s], c), max(hi[s], c)
    mid = [(x + y) / 2 for x, y in zip(lo, hi)]
    th = sorted(y - x for x, y in zip(lo, hi))[nb // 2]
    mean = sum(mid) / nb
    rms = math.sqrt(sum((m - mean) ** 2 for m in mid) / nb)
    ang = [-math.pi + (i + 0.5) * 2 * math.pi / nb for i in range(nb)]
    return rms, th, vtu.harmonics(ang, mid, 8)[1:]


def check_oval(st, label):
    fr, W, inner, edge, rough = sheet(st, label)
    rate, tilt = midplane_frames(st, fr)
    t50, t90 = tilt[len(tilt) // 2], tilt[int(0.9 * (len(tilt) - 1))]
    pts = [st.points[i] for i in st.boundary_vertices()]
    warp, rim_th, hw = rim_warp([fr.coords(p) for p in pts])
    print("%s: rim (beyond 0.85 of the outline) mid-line height RMS %.3f (%.3f of the rim's thickness %.2f), "
          "harmonics k=1..8 %s" % (label, warp, warp / rim_th, rim_th, fmt(hw, "%.3f")))
    print("%s: length / width %.2f; thickness / width (across, y) %.3f, inside %.3f; inside 0.6 of the extents: "
          "specified growth rate along the normal (volume mean) %.3f; polarity of the %d elements spanning the "
          "mid-surface off the normal by median %.1f, 90th percentile %.1f degrees"
          % (label, fr.length[0] / fr.length[1], fr.length[2] / fr.length[1], inner / fr.length[1], rate,
             len(tilt), t50, t90))
    check(abs(fr.axes[0][0]) > 0.99 and abs(fr.axes[2][2]) > 0.99,
          "%s: the sheet is not long along x (grad POL2) and thin along z (grad POL)" % label)
    check(fr.length[0] / fr.length[1] > 1.5, "%s: not oval (length / width %.2f <= 1.5)" % (label, fr.length[0] / fr.length[1]))
    check(fr.length[2] / fr.length[1] < 0.16, "%s: not a thin sheet (thickness / width %.3f >= 0.16)"
          % (label, fr.length[2] / fr.length[1]))
    check(inner / fr.length[1] < 0.13, "%s: not a thin sheet inside (thickness inside / width %.3f >= 0.13)"
          % (label, inner / fr.length[1]))
    # kpar = 0: the sheet is not to grow in thickness; a polarity tilted off
    # the normal at the midplane turns kpar2 and kper into thickening
    check(rate < 0.03, "%s: the sheet grows in thickness (specified rate along the normal %.3f >= 0.03)" % (label, rate))
    check(t90 < 20, "%s: the polarity at the midplane is off the normal (90th percentile %.1f >= 20 degrees)"
          % (label, t90))
    check(edge / inner < 1.15, "%s: the rim is a thick bead (rim / inside %.2f >= 1.15)" % (label, edge / inner))
    check(rough < 0.05, "%s: the rim is lumpy (RMS deviation from an ellipse %.4f >= 0.05)" % (label, rough))


# ---- leaves: fig16h-i (taper) and fig16j-k (petiole) --------------------------

def leaf_profile(st, nb=20):
    """Widths (y-extent) of nb slices of equal length along x from the base
    (min x, the +ORG2 end), the length and the frame."""
    pts = st.points
    fr = vtu.frame(pts)
    xs = [p[0] for p in pts]
    lo, L = min(xs), max(xs) - min(xs)
    ylo, yhi = [math.inf] * nb, [-math.inf] * nb
    for x, y, _ in pts:
        b = min(nb - 1, int((x - lo) / L * nb))
        ylo[b], yhi[b] = min(ylo[b], y), max(yhi[b], y)
    return [h - l for l, h in zip(ylo, yhi)], L, fr


def check_taper(st):
    w, L, fr = leaf_profile(st)
    k = max(range(len(w)), key=lambda i: w[i])
    base, tip = sum(w[:5]) / 5, sum(w[-5:]) / 5
    rise = all(w[b + 1] >= 0.95 * w[b] for b in range(1, k))
    stalk = max(w[1:5]) / min(w[1:5])
    print("fig16h-i: extents %.2f %.2f %.2f; widths from the base %s; widest %.2f at %d%% of the length; "
          "base / tip quarter %.2f; slices 2-5 max / min %.2f"
          % (fr.length[0], fr.length[1], fr.length[2], fmt(w), w[k], round(100 * (k + 0.5) / len(w)), base / tip, stalk))
    check(abs(fr.axes[0][0]) > 0.99 and abs(fr.axes[2][2]) > 0.99, "fig16h-i: the leaf is not along x and thin along z")
    check(fr.length[1] / fr.length[2] > 2, "fig16h-i: not a sheet")
    check(k >= 11, "fig16h-i: the widest part is not in the distal half")
    check(base / tip < 0.6, "fig16h-i: the base is not narrower than the distal part (no taper)")
    check(rise, "fig16h-i: the width does not rise steadily from the base to the widest part")
    check(stalk > 1.5, "fig16h-i: a stalk of constant width, not a taper (slices 2-5 max / min %.2f)" % stalk)


def check_petiole(st):
    w, L, fr = leaf_profile(st)
    k = max(range(len(w)), key=lambda i: w[i])
    smin, smax = min(w[1:5]), max(w[1:5])
    print("fig16j-k: extents %.2f %.2f %.2f; widths from the base %s; widest %.2f at %d%% of the length; "
          "stalk (5-25%% of the length) %.2f-%.2f (max / min %.2f, / widest %.2f)"
          % (fr.length[0], fr.length[1], fr.length[2], fmt(w), w[k], round(100 * (k + 0.5) / len(w)),
             smin, smax, smax / smin, smax / w[k]))
    check(abs(fr.axes[0][0]) > 0.99 and abs(fr.axes[2][2]) > 0.99, "fig16j-k: the leaf is not along x and thin along z")
    check(smax / smin < 1.3, "fig16j-k: no stalk of nearly constant width at the base")
    check(smax / w[k] < 0.4, "fig16j-k: the stalk is not narrow compared with the blade")
    check(k > 6, "fig16j-k: the blade is not beyond the stalk")


# ---- fig10d-f: an egg ----------------------------------------------------------

def check_egg(st):
    faces = st.boundary_faces()
    zs = [p[2] for p in st.points]
    zlo, H = min(zs), max(zs) - min(zs)
    wx = max(p[0] for p in st.points) - min(p[0] for p in st.points)
    wy = max(p[1] for p in st.points) - min(p[1] for p in st.points)
    nb = 20  # the radius profile: mean distance from the section's centroid of the surface's
    r = []   # cut with the planes z = zlo + (b + 1/2) H / nb, from the bottom
    for b in range(nb):
        cut = vtu.section(st.points, faces, 2, zlo + (b + 0.5) * H / nb)
        cx = sum(p[0] for p in cut) / len(cut)
        cy = sum(p[1] for p in cut) / len(cut)
        r.append(sum(math.hypot(p[0] - cx, p[1] - cy) for p in cut) / len(cut))
    k = max(range(nb), key=lambda i: r[i])
    offset = (k + 0.5) / nb - 0.5  # widest point above (+) the mid-height, fraction of the height
    # a neck (light bulb): the profile bends outwards (r'' > 0) somewhere between the ends
    neck = max(r[b - 1] - 2 * r[b] + r[b + 1] for b in range(2, nb - 2)) / r[k]
    lo_, hi_ = sum(r[3:7]) / 4, sum(r[13:17]) / 4  # mean radius at 15-35% and 65-85% of the height
    print("fig10d-f: height %.2f, widths %.2f x %.2f (height / width %.2f); radius profile from the bottom %s; "
          "widest at %.2f of the height (%+.2f from the middle); radius at 65-85%% / at 15-35%% %.2f; "
          "largest outward bend of the profile (second difference / max radius) %.3f"
          % (H, wx, wy, 2 * H / (wx + wy), fmt(r), (k + 0.5) / nb, offset, hi_ / lo_, neck))
    check(abs(wx - wy) / wx < 0.03, "fig10d-f: not round about the vertical axis")
    check(1.15 < 2 * H / (wx + wy) < 1.6, "fig10d-f: not an egg's proportions (height / width %.2f)" % (2 * H / (wx + wy)))
    check(0.04 <= offset <= 0.25, "fig10d-f: the widest point is not above the middle, towards the blunt end (%+.2f)" % offset)
    check(hi_ / lo_ > 1.1, "fig10d-f: the lower end does not taper more than the upper (radius ratio %.2f)" % (hi_ / lo_))
    check(neck < 0.008, "fig10d-f: the profile has a neck (a light bulb, not an egg): %.3f" % neck)


# ---- fig17: the outgrowth ------------------------------------------------------

def frames_at_initiation(st):
    """Print the polarity frame around the strand when the outgrowth starts
    growing (the first stage after t = 4.5 in the run's directory): in rings
    of horizontal distance from the strand, above its lower end, the
    median |vertical component| of p (grad POL), q (grad POL2 made
    orthogonal to p) and r = p x q, and of q's azimuthal component."""
    import xml.etree.ElementTree as ET
    pvd = [f for f in os.listdir(st.outdir) if f.endswith(".pvd")]
    if not pvd:
        return
    sets = ET.parse(os.path.join(st.outdir, pvd[0])).getroot().iter("DataSet")
    first = next((d.get("file") for d in sets if float(d.get("timestep")) > 4.5 + 1e-6), None)
    if first is None:
        return
    s0 = vtu.Stage(os.path.join(st.outdir, first))
    S = s0.point_data["STRAND"]
    strand = [s0.points[i] for i in range(len(S)) if S[i] >= 0.99]
    sx = sum(p[0] for p in strand) / len(strand)
    sy = sum(p[1] for p in strand) / len(strand)
    zlo = min(p[2] for p in strand)
    P, Q = s0.cell_data["polarity"], s0.cell_data["polarity2"]
    rings = [(0, 0.5), (0.5, 1.0), (1.0, 1.5), (2.0, 3.0)]
    acc = [([], [], [], []) for _ in rings]
    for e, cell in enumerate(s0.cells):
        c = [sum(s0.points[i][k] for i in cell) / len(cell) for k in range(3)]
        r = math.hypot(c[0] - sx, c[1] - sy)
        if c[2] <= zlo:
            continue
        for (lo, hi), a in zip(rings, acc):
            if lo <= r < hi:
                p, q = P[e], Q[e]
                rr = (p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0])
                az = (-(c[1] - sy) / max(r, 1e-12), (c[0] - sx) / max(r, 1e-12))
                a[0].append(abs(p[2])); a[1].append(abs(q[2])); a[2].append(abs(rr[2]))
                a[3].append(abs(q[0] * az[0] + q[1] * az[1]))
    med = lambda v: sorted(v)[len(v) // 2] if v else float("nan")
    print("fig17: at %s (t = %.2f), above the strand's lower end, median |vertical| of p, q, r and |q azimuthal| "
          "in rings around the strand: %s" % (first, s0.time, "; ".join(
              "r %.1f-%.1f (%d elements) %.2f %.2f %.2f %.2f" % (lo, hi, len(a[0]), med(a[0]), med(a[1]), med(a[2]), med(a[3]))
              for (lo, hi), a in zip(rings, acc))))


def check_outgrowth(st):
    S = st.point_data["STRAND"]
    strand = [st.points[i] for i in range(len(S)) if S[i] >= 0.99]
    check(len(strand) > 0, "fig17: no strand")
    sx = sum(p[0] for p in strand) / len(strand)
    sy = sum(p[1] for p in strand) / len(strand)
    bnd = [st.points[i] for i in st.boundary_vertices()]
    # upper and lower surface in rings of horizontal distance r from the strand
    nr = 9
    top = [-math.inf] * nr
    for x, y, z in bnd:
        k = int(math.hypot(x - sx, y - sy))
        if k < nr:
            top[k] = max(top[k], z)
    # the leaf's thickness away from the outgrowth: the median, over unit cells
    # of the (x, y) plane at r = 4-8, of the z-extent of the boundary points in the cell
    cells = {}
    for x, y, z in bnd:
        key = (int(math.floor(x)), int(math.floor(y)))
        lo_, hi_ = cells.get(key, (math.inf, -math.inf))
        cells[key] = (min(lo_, z), max(hi_, z))
    th = sorted(hi_ - lo_ for (i, j), (lo_, hi_) in cells.items()
                if 4 <= math.hypot(i + 0.5 - sx, j + 0.5 - sy) < 8)
    thick = th[len(th) // 2]
    surf = max(top[4:8])  # the upper surface's highest point at r = 4-8
    height = top[0] - surf
    # the outgrowth's apex: the highest boundary point; its horizontal distance from the strand
    apex = max(bnd, key=lambda p: p[2])
    off = math.hypot(apex[0] - sx, apex[1] - sy)
    fr = vtu.frame(st.points)
    print("fig17: extents %.2f %.2f %.2f; strand %d vertices at (%.2f, %.2f); highest surface point in rings r = 0-1, 1-2, ... "
          "around the strand %s; outgrowth %.2f above the upper surface at r = 4-8 (%.2f leaf thicknesses; leaf %.2f thick "
          "there); apex %.2f from the strand"
          % (fr.length[0], fr.length[1], fr.length[2], len(strand), sx, sy, fmt(top), height, height / thick, thick, off))
    # slenderness: the upper surface in rings of 0.5 around the strand, and
    # the radius where it falls to half the outgrowth's height over r = 4-8
    top2 = [-math.inf] * 16
    for x, y, z in bnd:
        k = int(2 * math.hypot(x - sx, y - sy))
        if k < 16:
            top2[k] = max(top2[k], z)
    half = None
    for k in range(1, 16):
        if top2[k] - surf < height / 2 <= top2[k - 1] - surf:
            a, b = top2[k - 1] - surf, top2[k] - surf
            half = 0.5 * (k - 0.5 + (a - height / 2) / (a - b))
            break
    print("fig17: upper surface in rings of 0.5 around the strand %s; half the outgrowth's height reached at r = %s"
          " (height / that diameter %s)" % (fmt(top2), "%.2f" % half if half else "-",
                                           "%.2f" % (height / (2 * half)) if half else "-"))
    frames_at_initiation(st)
    check(max(top[:2]) >= max(top[2:]), "fig17: the surface is not highest within 2 of the strand")
    check(off < 1.6, "fig17: the outgrowth is not centred on the strand (apex %.2f from it)" % off)
    check(height / thick > 0.9, "fig17: no distinct outgrowth (%.2f leaf thicknesses above the leaf)" % (height / thick))


SCENES = {
    "fig13c_kper": lambda st: check_disc(st, "fig13c kper"),
    "fig16e_sphere_disc": lambda st: check_disc(st, "fig16e"),
    "fig16f_sphere_cylinder": cylinder,
    "fig16g_sphere_oval_sheet": lambda st: check_oval(st, "fig16g"),
    "fig16h_leaf_taper": check_taper,
    "fig16j_leaf_petiole": check_petiole,
    "fig17_kanadi_outgrowth": check_outgrowth,
    "fig10d_sphere_pole_source": check_egg,
}


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    exe, src, work = sys.argv[1:4]
    names = sys.argv[4:] or list(SCENES)
    os.makedirs(work, exist_ok=True)
    for arg in names:
        name, _, out = arg.partition("=")
        if name not in SCENES:
            sys.exit("unknown scene %s (known: %s)" % (name, ", ".join(SCENES)))
        st = run_model(exe, src, work, name, out or None)
        SCENES[name](st)
    if FAILURES:
        print("%d check(s) failed" % len(FAILURES))
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
