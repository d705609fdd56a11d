#!/usr/bin/python3
"""A restarted run against the same run made straight: the same particles, probes and logs.

  check_restart.py STRAIGHT RESTARTED [--tol T]

Compares the last snapshots (every field, particles matched by id), probes.csv and probes.h5, the
non-timing columns of steps.csv (every step exactly once, 1..N, in order) and the XDMF index (the same
snapshot times, every file it names opens). With --tol 0 (the default) values must be bitwise equal; with
--tol T each field's largest difference must be within T of that field's largest magnitude (a restart on
another rank count, whose sums run in another order).
"""
import argparse
import csv
import glob
import os
import re
import sys

import h5py
import numpy as np

TIMING = {"t_neighbor", "t_operators", "t_assembly", "t_preconditioner", "t_solve", "t_output", "t_pinning", "t_matrix",
          "t_step",
          # the cluster search's labels are the same whatever the thread schedule, but the number of sweeps it
          # takes to get there is not (labels lowered in place by other threads speed a sweep up)
          "cluster_sweeps",
          # whether the solver kept the last step's structure: a restarted run has none at its first step (the
          # solution is the same to the bit either way: test/scripts/check_keep_structure.py)
          "structure_kept"}


def last_snapshot(run):
    files = sorted(glob.glob(os.path.join(run, "snapshots", "particles_*.h5")))
    with h5py.File(files[-1], "r") as f:
        order = np.argsort(f["id"][:])
        return files[-1], {k: f[k][:][order] for k in f.keys()}, float(f.attrs["time"])


def xdmf_entries(run):
    text = open(os.path.join(run, "particles.xdmf")).read()
    times = [float(t) for t in re.findall(r'<Time Value="([^"]+)"', text)]
    files = sorted(set(re.findall(r'>(snapshots/particles_\d+\.h5):/', text)))
    return times, files


def close(a, b, tol):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        return False, "shapes %s and %s" % (a.shape, b.shape)
    d = float(np.max(np.abs(a - b))) if a.size else 0.0
    scale = float(np.max(np.abs(a))) if a.size else 0.0
    ok = d == 0.0 if tol == 0 else d <= tol * max(scale, 1e-300)
    return ok, "largest difference %.3g (scale %.3g)" % (d, scale)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("straight")
    ap.add_argument("restarted")
    ap.add_argument("--tol", type=float, default=0.0)
    args = ap.parse_args()
    ok = True

    def report(good, what):
        nonlocal ok
        ok = ok and good
        print(("ok   " if good else "FAIL ") + what)

    fa, a, ta = last_snapshot(args.straight)
    fb, b, tb = last_snapshot(args.restarted)
    report(ta == tb, "last snapshot time %.9g and %.9g" % (ta, tb))
    report(np.array_equal(a["id"], b["id"]), "the same %d particle ids in the last snapshots" % len(a["id"]))
    for k in ("position", "velocity", "pressure", "number_density", "kind"):
        good, msg = close(a[k], b[k], args.tol)
        report(good, "last snapshot %s: %s" % (k, msg))

    pa = list(csv.reader(open(os.path.join(args.straight, "probes.csv"))))
    pb = list(csv.reader(open(os.path.join(args.restarted, "probes.csv"))))
    report(pa[0] == pb[0] and len(pa) == len(pb), "probes.csv: %d and %d rows, header %s" % (len(pa) - 1, len(pb) - 1, pb[0]))
    if len(pa) == len(pb) and len(pa) > 1:
        good, msg = close(np.array(pa[1:], dtype=float), np.array(pb[1:], dtype=float), args.tol)
        report(good, "probes.csv values: " + msg)
    with h5py.File(os.path.join(args.straight, "probes.h5"), "r") as f, \
            h5py.File(os.path.join(args.restarted, "probes.h5"), "r") as g:
        for k in f.keys():
            good, msg = close(f[k][:], g[k][:], args.tol)
            report(good, "probes.h5 %s (%d samples): %s" % (k, len(f[k]), msg))

    sa = list(csv.DictReader(open(os.path.join(args.straight, "steps.csv"))))
    sb = list(csv.DictReader(open(os.path.join(args.restarted, "steps.csv"))))
    steps = [int(r["step"]) for r in sb]
    report(steps == list(range(1, len(sb) + 1)) and len(sa) == len(sb),
           "steps.csv: steps 1..%d, each once (straight run: %d rows)" % (len(sb), len(sa)))
    if len(sa) == len(sb):
        cols = [c for c in sa[0] if c not in TIMING]
        if args.tol == 0:
            differ = [c for c in cols if any(r[c] != s[c] for r, s in zip(sa, sb))]
            report(not differ, "steps.csv columns %s equal in every row%s"
                   % (", ".join(cols), "" if not differ else "; differ: " + ", ".join(differ)))
        else:
            for c in ("time", "dt", "fluid"):
                good, msg = close([float(r[c]) for r in sa], [float(r[c]) for r in sb], args.tol)
                report(good, "steps.csv %s: %s" % (c, msg))

    xa, _ = xdmf_entries(args.straight)
    xb, files = xdmf_entries(args.restarted)
    report(xa == xb, "particles.xdmf: %d and %d snapshots at the same times" % (len(xa), len(xb)))
    opened = 0
    for name in files:
        with h5py.File(os.path.join(args.restarted, name), "r") as f:
            opened += "position" in f
    report(opened == len(files) == len(xb), "every snapshot the restarted index names opens (%d)" % opened)
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
