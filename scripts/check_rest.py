#!/usr/bin/python3
"""A tank at rest under constant gravity must hold still with a hydrostatic pressure.

Reads the last snapshot of RUN (particles.xdmf's newest .h5) and RUN/parameters.xml. Over the fluid particles
deeper than --skin d0 below the surface at rest it reports the RMS and max of (p - rho g (h - z)) / (rho g h)
and the RMS and largest fluid speed divided by sqrt(g h); exits 1 when a tolerance given is exceeded.

  scripts/check_rest.py out/rest --max-rms 0.03 --max-rms-speed 0.02 --until 10 --no-loss

It also prints where the top of the fluid is and how its density below the skin changed against the first
snapshot and its mean number density below the skin over n0 (a fluid whose volume creeps), and the RMS speed and mean pressure error in layers of 3 d0.
With --until T the run must have completed to t = T (summary.json); with --no-loss the last snapshot must hold
every fluid particle of the start (none escaped, none removed). steps.csv's rms_speed column, when present,
gives the largest RMS speed over the run as well.
"""
import json
import os
import argparse
import glob
import math
import sys

import h5py
import numpy as np

sys.path.insert(0, __import__("os").path.dirname(__file__))
from check_hydrostatic import array, parameters  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--skin", type=float, default=1.0, help="leave out fluid within this many d0 of the surface")
    ap.add_argument("--max-rms", type=float, default=None)
    ap.add_argument("--min-rms", type=float, default=None,
                    help="the RMS pressure error must be at least this (a test that two rules differ)")
    ap.add_argument("--max-speed", type=float, default=None)
    ap.add_argument("--max-rms-speed", type=float, default=None)
    ap.add_argument("--until", type=float, default=None, help="the run must have completed to this time [s]")
    ap.add_argument("--no-loss", action="store_true", help="no fluid particle may be lost")
    ap.add_argument("--closed", action="store_true",
                    help="a closed, full tank: its pressure is fixed only up to a constant (the PPE's pinned "
                         "particle sets it), so the error is measured about its mean, which is printed")
    args = ap.parse_args()
    prm = parameters(args.run + "/parameters.xml")
    dim = int(prm["Dimension"])
    g = abs(array(prm["Scene/Gravity/Acceleration"])[dim - 1])
    rho = float(prm["Fluid/Density"])
    h = array(prm["Scene/Water/Upper Corner"])[dim - 1]
    d0 = float(prm["Scene/Particle Spacing"])
    snapshots = sorted(glob.glob(args.run + "/snapshots/particles_*.h5"))
    last = snapshots[-1]
    with h5py.File(last, "r") as f:
        t = float(f.attrs["time"])
        kind = f["kind"][:]
        x = f["position"][:]
        u = f["velocity"][:]
        p = f["pressure"][:]
        nd = f["number_density"][:]
    fluid = kind == 0
    z = x[fluid, dim - 1]
    deep = z < h - args.skin * d0
    # Volume: where the top of the fluid is against the first snapshot, and the mean number density below the
    # skin against n0 of the lattice (the standard kernel w = re/r - 1 summed over the cubic lattice, as the
    # solver's n0): a fluid whose volume creeps shows both.
    with h5py.File(snapshots[0], "r") as f:
        z_start = f["position"][:][f["kind"][:] == 0, dim - 1]
    re = float(prm["Scheme/Number Density re/d0"])
    m = int(math.ceil(re)) + 1
    grid = np.array(np.meshgrid(*[np.arange(-m, m + 1)] * dim)).reshape(dim, -1).T
    r = np.linalg.norm(grid, axis=1)
    n0 = float(np.sum(np.where((r > 0) & (r < re), re / np.where(r > 0, r, 1) - 1, 0)))
    print("fluid top z %.4f -> %.4f m; mean number density below the skin %.3f n0 (n0 = %.4f)"
          % (z_start.max(), z.max(), nd[fluid][deep].mean() / n0, n0))
    err = (p[fluid][deep] - rho * g * (h - z[deep])) / (rho * g * h)
    if args.closed:
        print("closed tank: the pressure's mean offset from rho g (h - z), taken out: %.1f Pa (%.4f rho g h)"
              % (err.mean() * rho * g * h, err.mean()))
        err = err - err.mean()
    rms = float(np.sqrt(np.mean(err ** 2)))
    worst = float(np.max(np.abs(err)))
    speeds = np.linalg.norm(u[fluid], axis=1) / math.sqrt(g * h)
    speed = float(np.max(speeds))
    rms_speed = float(np.sqrt(np.mean(speeds ** 2)))
    print("%s at t = %.4g s: %d fluid particles below the skin; pressure error / (rho g h): RMS %.4f, max %.4f; "
          "speed / sqrt(g h): RMS %.2e, max %.2e" % (last, t, int(deep.sum()), rms, worst, rms_speed, speed))
    # Where the motion is: RMS speed and mean pressure error in layers of 3 d0 from the floor.
    floor = float(array(prm["Scene/Tank/Lower Corner"])[dim - 1])
    zf, errs = x[fluid, dim - 1], (p[fluid] - rho * g * (h - x[fluid, dim - 1])) / (rho * g * h)
    layers = []
    for lo in np.arange(floor, zf.max() + 1e-12, 3 * d0):
        m = (zf >= lo) & (zf < lo + 3 * d0)
        if m.any():
            layers.append("%.3f-%.3f m: %.2e / %+.3f" % (lo, lo + 3 * d0, np.sqrt(np.mean(speeds[m] ** 2)),
                                                         float(np.mean(errs[m]))))
    print("layers (RMS speed / sqrt(g h) / mean p error over rho g h): " + "; ".join(layers))
    ok = True
    with open(os.path.join(args.run, "summary.json")) as f:
        summary = json.load(f)
    fluid0 = int(summary["particles"]["fluid"])
    print("status: %s; %d steps to t = %.6g s; fluid particles %d at the start, %d at the end (%d escaped)"
          % (summary["status"], summary["steps"], summary["end_time"], fluid0, int(fluid.sum()),
             summary.get("escaped_particles", 0)))
    steps_csv = os.path.join(args.run, "steps.csv")
    if os.path.exists(steps_csv):
        import csv
        rows = list(csv.DictReader(open(steps_csv)))
        if rows and "rms_speed" in rows[0]:
            peak = max(rows, key=lambda r: float(r["rms_speed"]))
            print("largest RMS fluid speed over the run: %.2e sqrt(g h) at t = %s s"
                  % (float(peak["rms_speed"]) / math.sqrt(g * h), peak["time"]))
    if args.until is not None and not (summary["status"] == "completed" and summary["end_time"] >= args.until - 1e-9):
        print("FAIL: the run did not complete to t = %g s" % args.until)
        ok = False
    if args.no_loss and int(fluid.sum()) != fluid0:
        print("FAIL: %d fluid particles lost" % (fluid0 - int(fluid.sum())))
        ok = False
    if int(deep.sum()) == 0:
        print("FAIL: no fluid below the skin")
        ok = False
    if args.max_rms is not None and not rms <= args.max_rms:
        print("FAIL: RMS pressure error %.4f > %.4f" % (rms, args.max_rms))
        ok = False
    if args.min_rms is not None and not rms >= args.min_rms:
        print("FAIL: RMS pressure error %.4f < %.4f" % (rms, args.min_rms))
        ok = False
    if args.max_speed is not None and not speed <= args.max_speed:
        print("FAIL: max speed %.2e > %.2e" % (speed, args.max_speed))
        ok = False
    if args.max_rms_speed is not None and not rms_speed <= args.max_rms_speed:
        print("FAIL: RMS speed %.2e > %.2e" % (rms_speed, args.max_rms_speed))
        ok = False
    if ok and (args.max_rms is not None or args.max_speed is not None or args.max_rms_speed is not None
               or args.until is not None or args.no_loss):
        print("PASS")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
