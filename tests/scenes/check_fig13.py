"""Shapes of the fig13 scenes (anisotropic growth of a sphere along or
across a diffused polariser), measured from the last stage of each shipped
model with the standard-library reader in vtu.py, against the paper's
figure 13: pointed ellipsoids (a-c kpar), an indented disc (a kper), a cup
(b kper), a four-pointed star (d kpar), two crossed sheets (d kper).

usage: python3 check_fig13.py SPROUT SOURCE_DIR OUTROOT [--reuse] [SCENE ...]
(SCENE=DIR measures the last stage of a run already in DIR, e.g. one made
with `build/sprout run models/fig13c_kpar.lua -o DIR --param t_grow=3`.)
"""
import math
import sys

import common
import vtu

ELLIPSE_95 = math.sqrt(1 - 0.95 ** 2)  # section radius at 95% of the half-length, ellipse: 0.312


def boundary(st):
    faces = st.boundary_faces()
    bv = sorted({i for f in faces for i in f})
    return faces, bv


def tip_frames(rep, st, scene, name, t_grow0=2.0):
    """Notes on the polarity at the tips: at the first growth stage (the
    sphere, axis z), of the elements with |z| > 0.9 at each pole, how many
    have no polarity or one more than 45 degrees off z; at the last stage,
    the same for the elements beyond 0.85 of each half-length of the
    principal axis, with their median angle to it; and the tip radius at
    0.95 L / the largest radius over the last unit of growth time."""
    def angle(p, ax):
        n = math.sqrt(sum(x * x for x in p))
        return None if n == 0 else math.degrees(math.acos(min(1.0, abs(vtu._dot(p, ax)) / n)))

    def count(angles):
        none = sum(1 for a in angles if a is None)
        good = sorted(a for a in angles if a is not None)
        return "%d elements: %d without, %d > 45 deg, median %.0f deg" % (
            len(angles), none, sum(1 for a in good if a > 45), good[len(good) // 2] if good else float("nan"))

    s0 = common.stage_after(st, name, t_grow0)
    if s0 is None:
        return
    out = []
    for sgn in (1, -1):
        ang = [angle(s0.cell_data["polarity"][e], (0, 0, 1)) for e, c in enumerate(s0.cells)
               if sgn * sum(s0.points[i][2] for i in c) / len(c) > 0.9]
        out.append("%s pole %s" % ("upper" if sgn > 0 else "lower", count(ang)))
    rep.note(scene, "first growth stage (t = %.2f): %s" % (s0.time, "; ".join(out)))
    faces, bv = boundary(st)
    c, ev, ax = vtu.principal_axes([st.points[i] for i in bv])
    s = [vtu._dot(vtu._sub(p, c), ax[0]) for p in st.points]
    ends = {1: max(s), -1: -min(s)}
    out = []
    for sgn in (1, -1):
        ang = [angle(st.cell_data["polarity"][e], ax[0]) for e, cell in enumerate(st.cells)
               if sgn * sum(s[i] for i in cell) / len(cell) > 0.85 * ends[sgn]]
        out.append("%s end %s" % ("+" if sgn > 0 else "-", count(ang)))
    rep.note(scene, "last stage, beyond 0.85 L: %s" % "; ".join(out))
    hist = []
    for k in range(6):  # the stages nearest t_end - 1, t_end - 0.8, ... t_end
        sk = common.stage_after(st, name, st.time - 1.0 + 0.2 * k - 0.05)
        if sk is None:
            break
        fk, bk = boundary(sk)
        ck, _, axk = vtu.principal_axes([sk.points[i] for i in bk])
        rk = vtu.radial_profile(sk.points, fk, ck, axk[0], [k / 20.0 for k in range(-19, 20)])[2]
        tk = vtu.radial_profile(sk.points, fk, ck, axk[0], [0.95, -0.95])[2]
        # residual strain rate (Frobenius norm, volume mean) beyond 0.85 of
        # each half-length and over the middle half of the length
        sk_s = [vtu._dot(vtu._sub(p, ck), axk[0]) for p in sk.points]
        hi_, lo_ = max(sk_s), -min(sk_s)
        acc = {"tip": [0.0, 0.0], "mid": [0.0, 0.0]}
        for e, cell in enumerate(sk.cells):
            a = sum(sk_s[i] for i in cell) / len(cell)
            where = "tip" if a > 0.85 * hi_ or -a > 0.85 * lo_ else "mid" if abs(a) < 0.5 * min(hi_, lo_) else None
            if where:
                w = sk.cell_data["volume"][e]
                acc[where][0] += w * math.sqrt(sum(x * x for x in sk.cell_data["residual_strain_rate"][e]))
                acc[where][1] += w
        hist.append("%.1f: %.2f/%.2f (residual %.3f tips, %.3f middle)"
                    % (sk.time - t_grow0, tk[0] / max(rk), tk[1] / max(rk),
                       acc["tip"][0] / acc["tip"][1], acc["mid"][0] / acc["mid"][1]))
    if hist:
        rep.note(scene, "tip radius at 0.95 L / max (+/-) and residual strain rate (norm, volume mean) against "
                 "the growth time: %s" % "; ".join(hist))


def ellipsoid(rep, st, scene, min_aspect, flange_max=None):
    """A pointed ellipsoid: long along one axis; section radius at 95% of
    each half-length well under an ellipse's; no bulge at the midplane."""
    faces, bv = boundary(st)
    c, ev, ax = vtu.principal_axes([st.points[i] for i in bv])
    fr = [k / 20.0 for k in range(-19, 20)]
    lp, lm, r = vtu.radial_profile(st.points, faces, c, ax[0], fr)
    rmax = max(r)
    # width across: the extent of the boundary along the second axis
    s2 = [vtu._dot(vtu._sub(st.points[i], c), ax[1]) for i in bv]
    rep.note(scene, "section radius / max at 5%% steps of the half-length: %s"
             % " ".join("%.2f" % (x / rmax) for x in r))
    rep.check(scene, "length / width", (lp + lm) / (max(s2) - min(s2)), lo=min_aspect)
    _, _, tips = vtu.radial_profile(st.points, faces, c, ax[0], [0.95, -0.95])
    rep.check(scene, "tip +: radius at 0.95 L / max (ellipse %.3f)" % ELLIPSE_95, tips[0] / rmax, hi=0.26)
    rep.check(scene, "tip -: radius at 0.95 L / max (ellipse %.3f)" % ELLIPSE_95, tips[1] / rmax, hi=0.26)
    if flange_max is not None:
        mid = max(x for f, x in zip(fr, r) if abs(f) <= 0.1)
        shaft = sorted(x for f, x in zip(fr, r) if 0.2 <= abs(f) <= 0.4)
        rep.check(scene, "midplane radius / radius at 0.2-0.4 L (flange)", mid / shaft[len(shaft) // 2],
                  hi=flange_max)


def disc_frame(st, bv):
    """Centre, unit normal (the smallest principal axis, pointing to the
    +ORG side, where POL is largest) and in-plane frame of a disc."""
    c, ev, ax = vtu.principal_axes([st.points[i] for i in bv])
    n = ax[2]
    pol = st.point_data["POL"]
    top = max(range(len(st.points)), key=lambda i: pol[i])
    if vtu._dot(vtu._sub(st.points[top], c), n) < 0:
        n = tuple(-x for x in n)
    u, v = vtu.axis_frame(n)
    rec = []
    for i in bv:
        d = vtu._sub(st.points[i], c)
        x, y = vtu._dot(d, u), vtu._dot(d, v)
        rec.append((math.hypot(x, y), vtu._dot(d, n), math.atan2(y, x)))
    return c, n, rec


def rim_harmonics(rec, kmax=8):
    """Fourier amplitudes, relative to the mean, of the rim radius (the
    largest distance from the axis in 72 sectors) against the angle."""
    nb = 72
    rim = [0.0] * nb
    for r, h, a in rec:
        b = int((a + math.pi) / (2 * math.pi) * nb) % nb
        rim[b] = max(rim[b], r)
    ang = [-math.pi + (i + 0.5) * 2 * math.pi / nb for i in range(nb)]
    hs = vtu.harmonics(ang, rim, kmax)
    return [x / hs[0] for x in hs]


def face_heights(rec, rmax, nrings=10):
    """Height of the upper (+ normal) and lower surfaces in rings of radius:
    the largest / smallest normal coordinate of the boundary vertices."""
    up, lo = [-1e300] * nrings, [1e300] * nrings
    for r, h, a in rec:
        b = min(nrings - 1, int(r / rmax * nrings))
        up[b], lo[b] = max(up[b], h), min(lo[b], h)
    return up, lo


def fig13a_kpar(rep, run):
    st = run("fig13a_kpar")
    ellipsoid(rep, st, "fig13a kpar", 8.0)
    tip_frames(rep, st, "fig13a kpar", "fig13a_kpar")


def fig13b_kpar(rep, run):
    st = run("fig13b_kpar")
    ellipsoid(rep, st, "fig13b kpar", 8.0)
    tip_frames(rep, st, "fig13b kpar", "fig13b_kpar")


def fig13c_kpar(rep, run):
    st = run("fig13c_kpar")
    ellipsoid(rep, st, "fig13c kpar", 8.0, flange_max=1.15)
    tip_frames(rep, st, "fig13c kpar", "fig13c_kpar")


def fig13a_kper(rep, run):
    scene = "fig13a kper"
    st = run("fig13a_kper")
    faces, bv = boundary(st)
    c, n, rec = disc_frame(st, bv)
    R = max(r for r, h, a in rec)
    hi, lo = max(h for r, h, a in rec), min(h for r, h, a in rec)
    thick = hi - lo
    rep.check(scene, "thickness / diameter (oblate disc)", thick / (2 * R), hi=0.2)
    up, low = face_heights(rec, R)
    rep.note(scene, "upper / lower surface height in 10 rings: %s / %s"
             % (" ".join("%.2f" % x for x in up), " ".join("%.2f" % x for x in low)))
    # the dent: each face's highest ring above its centre, relative to the thickness
    rep.check(scene, "upper pole dent / thickness", (max(up) - up[0]) / thick, lo=0.12)
    rep.check(scene, "lower pole dent / thickness", (low[0] - min(low)) / thick, lo=0.12)
    # the mesh's waves (models/meshes/README.md): on the cubic-lattice
    # sphere the rim's four-fold harmonic was 0.0145, the faces' 0.0077 /
    # 0.0071 of the thickness; on the 24-fold ball 0.0003, 0.0013 / 0.0025
    hs = rim_harmonics(rec)
    rep.note(scene, "rim radius harmonics k=1..8 / mean: %s" % " ".join("%.4f" % x for x in hs[1:]))
    rep.check(scene, "four-fold rim harmonic / mean radius", hs[4], hi=0.005, fmt="%.4f")
    for side in (1, -1):
        ang = [a for r, h, a in rec if 0.3 * R < r < 0.8 * R and side * h > 0]
        hts = [side * h for r, h, a in rec if 0.3 * R < r < 0.8 * R and side * h > 0]
        fh = vtu.harmonics(ang, hts, 8)
        rep.note(scene, "%s face height (0.3-0.8 R) harmonics k=1..8 / thickness: %s"
                 % ("upper" if side > 0 else "lower", " ".join("%.4f" % (x / thick) for x in fh[1:])))
        rep.check(scene, "four-fold %s face height harmonic / thickness" % ("upper" if side > 0 else "lower"),
                  fh[4] / thick, hi=0.005, fmt="%.4f")
        # unstructured balls (no symmetry) grow lower waves here instead:
        # a three-fold of 0.050 / 0.048 of the thickness measured on one
        rep.check(scene, "largest %s face height harmonic k=1..8 / thickness" % ("upper" if side > 0 else "lower"),
                  max(fh[1:]) / thick, hi=0.02, fmt="%.4f")


def fig13b_kper(rep, run):
    scene = "fig13b kper"
    st = run("fig13b_kper")
    faces, bv = boundary(st)
    c, n, rec = disc_frame(st, bv)
    R = max(r for r, h, a in rec)
    hi, lo = max(h for r, h, a in rec), min(h for r, h, a in rec)
    height = hi - lo
    # n points from the centre towards the source (largest POL), which sinks
    # to the cup's inner floor: the cup opens towards -n, its rim top is the
    # smallest h, the source lies deep below it and the floor's outer face
    # just beyond it along the axis
    pol = st.point_data["POL"]
    top = max(range(len(st.points)), key=lambda i: pol[i])
    hpole = vtu._dot(vtu._sub(st.points[top], c), n)
    rim_h = min(h for r, h, a in rec if r > 0.8 * R)
    floor = max(h for r, h, a in rec if r < 0.1 * R) - hpole
    # 1.8: the round cups grown on the meshes tried measured 1.87-2.06
    # (docs/scenes.md); the square one 2.32, its corners adding 4% to R
    rep.check(scene, "width / height", 2 * R / height, lo=1.8)
    rep.check(scene, "source below the rim top / height (cup depth)", (hpole - rim_h) / height, lo=0.5)
    # a disc has the source on its outer face (floor 0: 0.02 measured on
    # fig13a kper's disc); a cup has it inside, on a floor far thinner than
    # the cup is high
    rep.check(scene, "floor thickness beyond the source / height (a cup)", floor / height, lo=0.1, hi=0.35)
    # a round rim: the square one of the cubic-lattice sphere had a
    # four-fold harmonic of 0.039, the oval ones of unstructured balls a
    # two-fold of 0.044-0.29; the 24-fold ball seeds neither
    hs = rim_harmonics(rec)
    rep.note(scene, "rim radius harmonics k=1..8 / mean: %s" % " ".join("%.4f" % x for x in hs[1:]))
    rep.check(scene, "four-fold rim harmonic / mean radius", hs[4], hi=0.01, fmt="%.4f")
    rep.check(scene, "largest rim harmonic k=1..8 / mean radius", max(hs[1:]), hi=0.025, fmt="%.4f")


def widths(st, bv, dirs):
    out = []
    for d in dirs:
        s = [vtu._dot(st.points[i], d) for i in bv]
        out.append(max(s) - min(s))
    return out


DIRS = [(1, 0, 0), (0, 1, 0), (0.5 ** 0.5, 0.5 ** 0.5, 0), (0.5 ** 0.5, -0.5 ** 0.5, 0), (0, 0, 1)]


def fig13d_kpar(rep, run):
    scene = "fig13d kpar"
    st = run("fig13d_kpar")
    faces, bv = boundary(st)
    wx, wy, d1, d2, h = widths(st, bv, DIRS)
    rep.note(scene, "widths x %.2f y %.2f diagonals %.2f %.2f height %.2f" % (wx, wy, d1, d2, h))
    rep.check(scene, "diagonal / axis width (points on the diagonals)", min(d1, d2) / max(wx, wy), lo=1.25)
    rep.check(scene, "height / diagonal width (flat star)", h / max(d1, d2), hi=0.3)


def fig13d_kper(rep, run):
    scene = "fig13d kper"
    st = run("fig13d_kper")
    faces, bv = boundary(st)
    wx, wy, d1, d2, h = widths(st, bv, DIRS)
    rep.note(scene, "widths x %.2f y %.2f diagonals %.2f %.2f height %.2f" % (wx, wy, d1, d2, h))
    rep.check(scene, "axis / diagonal width (sheets in x = 0, y = 0)", min(wx, wy) / max(d1, d2), lo=1.2)
    rep.check(scene, "height / axis width (sheets stand upright)", h / max(wx, wy), lo=1.1)
    # the sheets' thickness: boundary points in the outer half (|x| > w/4)
    # of the sheet y = 0, their spread in y
    ys = [st.points[i][1] for i in bv if abs(st.points[i][0]) > wx / 4 and abs(st.points[i][1]) < wy / 4]
    t = max(ys) - min(ys)
    rep.check(scene, "sheet thickness (outer halves) / width", t / wx, hi=0.3)


SCENES = {"fig13a_kpar": fig13a_kpar, "fig13a_kper": fig13a_kper, "fig13b_kpar": fig13b_kpar,
          "fig13b_kper": fig13b_kper, "fig13c_kpar": fig13c_kpar, "fig13d_kpar": fig13d_kpar,
          "fig13d_kper": fig13d_kper}

if __name__ == "__main__":
    common.main(SCENES, sys.argv)
