"""Shared driver of the scene checks: run a shipped model (or take the
output directory of a run), read its last stage, report measured values
against their bounds, and exit non-zero if any bound fails."""
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import vtu


def last_stage(outdir, name):
    """The last .vtu listed in outdir/name.pvd."""
    pvd = os.path.join(outdir, name + ".pvd")
    files = [d.get("file") for d in ET.parse(pvd).getroot().iter("DataSet")]
    if not files:
        raise ValueError("%s lists no stages" % pvd)
    return os.path.join(outdir, files[-1])


def run_model(sprout, source_dir, outroot, name):
    """Run models/NAME.lua into outroot/NAME (unless a finished run is
    already there with --reuse) and return its last stage, read."""
    outdir = os.path.join(outroot, name)
    if not (REUSE and os.path.exists(os.path.join(outdir, name + ".pvd"))):
        model = os.path.join(source_dir, "models", name + ".lua")
        done = subprocess.run([sprout, "run", model, "-o", outdir],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if done.returncode != 0:
            raise RuntimeError("%s failed (%d): %s" % (model, done.returncode, done.stderr[-2000:]))
    st = vtu.Stage(last_stage(outdir, name))
    st.outdir = outdir
    return st


def stage_after(st, name, t):
    """The first stage of st's run (st.outdir/name.pvd) whose time is > t,
    read, or None if the run's directory lists none."""
    pvd = os.path.join(st.outdir, name + ".pvd")
    for d in ET.parse(pvd).getroot().iter("DataSet"):
        if float(d.get("timestep")) > t + 1e-9:
            return vtu.Stage(os.path.join(st.outdir, d.get("file")))
    return None


def read_run(outdir, name):
    """The last stage already in outdir (a run made by hand, e.g. with
    --param or --set), read."""
    st = vtu.Stage(last_stage(outdir, name))
    st.outdir = outdir
    return st


REUSE = False


class Report:
    def __init__(self):
        self.failures = 0

    def check(self, scene, what, value, lo=None, hi=None, fmt="%.3f"):
        ok = (lo is None or value >= lo) and (hi is None or value <= hi)
        bound = []
        if lo is not None:
            bound.append(">= " + fmt % lo)
        if hi is not None:
            bound.append("<= " + fmt % hi)
        print("%-4s %-14s %-58s %s  (%s)" % ("ok" if ok else "FAIL", scene, what, fmt % value, ", ".join(bound)))
        sys.stdout.flush()
        if not ok:
            self.failures += 1
        return ok

    def note(self, scene, text):
        print("     %-14s %s" % (scene, text))
        sys.stdout.flush()


def main(scenes, argv):
    """argv: SPROUT SOURCE_DIR OUTROOT [--reuse] [scene ...]; a scene given
    as NAME=DIR measures the last stage already in DIR (its NAME.pvd)."""
    global REUSE
    if len(argv) < 4:
        sys.exit("usage: %s SPROUT SOURCE_DIR OUTROOT [--reuse] [SCENE ...]\nscenes: %s"
                 % (argv[0], " ".join(scenes)))
    sprout, source_dir, outroot = argv[1:4]
    rest = argv[4:]
    if "--reuse" in rest:
        REUSE = True
        rest.remove("--reuse")
    chosen = [s.partition("=") for s in rest] or [(s, "", "") for s in scenes]
    for s, _, _ in chosen:
        if s not in scenes:
            sys.exit("unknown scene %s (known: %s)" % (s, " ".join(scenes)))
    rep = Report()
    for s, _, given in chosen:
        if given:
            scenes[s](rep, lambda name, d=given: read_run(d, name))
        else:
            scenes[s](rep, lambda name: run_model(sprout, source_dir, outroot, name))
    if rep.failures:
        print("%d check(s) failed" % rep.failures)
        sys.exit(1)
    print("all checks passed")
