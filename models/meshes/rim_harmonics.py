"""The waves round a grown cup's or disc's rim, for the comparison of
meshes in docs/scenes.md: the rim radius (the largest distance of a
boundary vertex from the axis in each of 72 sectors; axis and centre as
tests/scenes/check_fig13.py finds them, the axis turned to point to +z)
against the angle round the axis, as Fourier amplitudes relative to the
mean radius with the angle of a crest of each wave from the x axis; also
the amplitudes of the rim's height (that of the outermost vertex in each
sector) against the angle, relative to the mean radius.

usage: python3 rim_harmonics.py OUTDIR NAME [--kmax K] [--series [--from T]]
       python3 rim_harmonics.py OUTDIR NAME --summary [PARAM=VALUE ...]
  OUTDIR/NAME.pvd lists the stages; the last is measured, or with
  --series every stage from t = T on (one line each: t and the
  amplitudes k = 1..K; a stage whose rim has a sector without a
  boundary vertex, as early on, is said so and not measured).
  --summary (models/meshes/rim_experiments.sh): one line, for the run of
  rim_experiment.lua with those parameters: with case=b the largest rim
  wave k = 1..8, the four-fold one and its crest, with sectors=N the
  N-fold one, and check_fig13.py's fig13b kper measures; with case=a
  check_fig13.py's fig13a kper measures."""
import cmath
import math
import os
import sys
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "scenes"))
import check_fig13  # noqa: E402
import vtu  # noqa: E402

NB = 72


def rim(st):
    faces, bv = check_fig13.boundary(st)
    c, n, rec = check_fig13.disc_frame(st, bv)
    if n[2] < 0:
        n = tuple(-x for x in n)
    d = n[0]
    u = (1 - d * n[0], -d * n[1], -d * n[2])  # x, projected on the plane normal to n
    lu = math.sqrt(sum(x * x for x in u))
    u = tuple(x / lu for x in u)
    v = (n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0])
    r, h = [0.0] * NB, [0.0] * NB
    for i in bv:
        p = vtu._sub(st.points[i], c)
        x, y = vtu._dot(p, u), vtu._dot(p, v)
        b = int((math.atan2(y, x) + math.pi) / (2 * math.pi) * NB) % NB
        if math.hypot(x, y) > r[b]:
            r[b], h[b] = math.hypot(x, y), vtu._dot(p, n)
    if min(r) == 0:
        raise ValueError("a sector of the rim has no boundary vertex")
    return n, r, h


def waves(values, mean, kmax):
    """(amplitude / mean, crest angle in degrees) for k = 1..kmax: values =
    A cos(k (theta - phi)) + ... gives A / mean and phi in [0, 360 / k)."""
    ang = [-math.pi + (i + 0.5) * 2 * math.pi / NB for i in range(NB)]
    out = []
    for k in range(1, kmax + 1):
        ck = sum(x * cmath.exp(-1j * k * a) for x, a in zip(values, ang)) / NB
        out.append((2 * abs(ck) / mean, (-math.degrees(cmath.phase(ck)) / k) % (360.0 / k)))
    return out


class Quiet:
    """check_fig13's report, keeping the values instead of printing them"""

    def __init__(self):
        self.values = {}

    def check(self, scene, what, value, **kw):
        self.values[what] = value

    def note(self, scene, text):
        pass


def summary(st, params):
    case, nsec = params.get("case", "b"), int(params.get("sectors", "0"))
    rep = Quiet()
    if case == "a":
        check_fig13.fig13a_kper(rep, lambda name: st)
        v = rep.values
        print("thickness/diameter %.3f  dents %.3f / %.3f  four-fold rim %.4f faces %.4f / %.4f  "
              "largest face k=1..8 %.4f / %.4f" % (
                  v["thickness / diameter (oblate disc)"], v["upper pole dent / thickness"],
                  v["lower pole dent / thickness"], v["four-fold rim harmonic / mean radius"],
                  v["four-fold upper face height harmonic / thickness"],
                  v["four-fold lower face height harmonic / thickness"],
                  v["largest upper face height harmonic k=1..8 / thickness"],
                  v["largest lower face height harmonic k=1..8 / thickness"]))
        return
    n, r, h = rim(st)
    w = waves(r, sum(r) / NB, max(8, nsec))
    k, (a, _) = max(enumerate(w[:8], 1), key=lambda kw: kw[1][0])
    check_fig13.fig13b_kper(rep, lambda name: st)
    v = rep.values
    print("largest k%d %.4f  k4 %.4f crest %5.1f%s  width/height %.3f depth %.3f floor %.3f" % (
        k, a, w[3][0], w[3][1], "  k%d %.4f" % (nsec, w[nsec - 1][0]) if nsec > 8 else "",
        v["width / height"], v["source below the rim top / height (cup depth)"],
        v["floor thickness beyond the source / height (a cup)"]))


def main(argv):
    args = argv[1:]
    if "--summary" in args:
        i = args.index("--summary")
        params = dict(a.split("=", 1) for a in args[i + 1:])
        outdir, name = args[:i]
        files = [d.get("file") for d in ET.parse(os.path.join(outdir, name + ".pvd")).getroot().iter("DataSet")]
        summary(vtu.Stage(os.path.join(outdir, files[-1])), params)
        return
    kmax, series, t0 = 8, False, 0.0
    if "--series" in args:
        series = True
        args.remove("--series")
    if "--from" in args:
        i = args.index("--from")
        t0 = float(args[i + 1])
        del args[i:i + 2]
    if "--kmax" in args:
        i = args.index("--kmax")
        kmax = int(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2 or not 1 <= kmax < NB // 2:
        sys.exit(__doc__)
    outdir, name = args
    files = [d.get("file") for d in ET.parse(os.path.join(outdir, name + ".pvd")).getroot().iter("DataSet")]
    if not files:
        sys.exit("%s/%s.pvd lists no stages" % (outdir, name))
    if series:
        print("t      " + " ".join("k=%-5d" % k for k in range(1, kmax + 1)))
        for f in files:
            st = vtu.Stage(os.path.join(outdir, f))
            if st.time < t0 - 1e-9:
                continue
            try:
                n, r, h = rim(st)
            except ValueError:  # too coarse yet: no boundary vertex in some sector
                print("%-6.2f (a sector of the rim has no boundary vertex)" % st.time)
                continue
            print("%-6.2f %s" % (st.time,
                                 " ".join("%.4f " % a for a, _ in waves(r, sum(r) / NB, kmax))))
        return
    st = vtu.Stage(os.path.join(outdir, files[-1]))
    n, r, h = rim(st)
    mean = sum(r) / NB
    print("%s: axis (%.3f, %.3f, %.3f), mean rim radius %.3f" % (files[-1], n[0], n[1], n[2], mean))
    print(" k  radius / mean  crest [deg]  height / mean radius")
    for k, ((a, ph), (ah, _)) in enumerate(zip(waves(r, mean, kmax), waves(h, mean, kmax)), 1):
        print("%2d  %.4f         %6.1f       %.4f" % (k, a, ph, ah))


if __name__ == "__main__":
    main(sys.argv)
