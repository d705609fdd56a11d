#!/usr/bin/python3
"""When the dam-break front of SPHERIC Test 2 reaches the gauges H3 (x = 1.488 m) and H2 (x = 0.992 m), from the
snapshots of each RUN (2D: the x-z slice, input/dambreak/spheric-slice-2d.xml; 3D: the case, gauges at y = 0.5):

- "2 cm": the first snapshot where the fluid column within d0/2 of the gauge line stands 2 cm or more (top of its
  highest particle, z + d0/2) - the experiment's criterion (shared/data/spheric_test2/README.md: H3 0.218 s, H2
  0.368 s);
- "tip": the first snapshot where the fluid's front (its smallest x) has passed the gauge.

The snapshot interval bounds the resolution in time (5 ms in the slice overlay). With --reservoir, for the 3D
runs whose probes.csv has the reservoir gauge H4 (x = 2.638 m): when its level has fallen by 10, 20 and 50 mm,
against the experiment's, and the time shift s that best fits H4(t + s) to the measured level over 0.1-0.7 s
(or to 60 ms before the run's end; a negative s: the run's reservoir drains later than the measured one). The case's H4 (number density) reads in
steps of d0/4, 5 mm at d0 = 0.02 m, so its "10 mm" is the first sample 15 mm down and its drop times come late by
up to a step's worth of fall (about 40 ms early in the collapse): the column-volume gauge H4c
(input/dambreak/heights-column-volume.xml), continuous, is used where the run has it.

With --scaled: the runs' fronts, MARIN's (its first 2 mm at H3 and H2) and Martin & Moyce's on one dimensionless
clock, T = t sqrt(g / H), as distances from the door over H (scaled()).

  scripts/front_arrival.py RUN [RUN ...] [--reservoir] [--scaled]
"""
import argparse
import glob
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from check_hydrostatic import parameters  # noqa: E402

GAUGES = (("H3", 1.488, 0.218), ("H2", 0.992, 0.368))
HERE = os.path.dirname(os.path.abspath(__file__))
MEASURED = os.path.join(HERE, "..", "test", "data", "spheric_test2", "test_case_2_exp_data.dat")
DROPS = (0.01, 0.02, 0.05)


def drop_times(t, h):
    """When the level h(t) has first fallen by each of DROPS below its level over t < 0.05 s."""
    h0 = np.median(h[t < 0.05])
    return [t[np.nonzero(h < h0 - d)[0][0]] if (h < h0 - d).any() else float("nan") for d in DROPS]


def reservoir(runs):
    exp = np.loadtxt(MEASURED, skiprows=1)
    te, he = exp[:, 0], exp[:, 12]  # the 13th column is H4 in the drawing's names too (README)
    print("\n| run | H4 down 10 mm [s] | 20 mm [s] | 50 mm [s] | best shift s [s] | RMS at s [m] | RMS at 0 [m] |")
    print("|---|---|---|---|---|---|---|")
    print("| experiment | %.3f | %.3f | %.3f | - | - | - |" % tuple(drop_times(te, he)))
    for run in runs:
        path = os.path.join(run, "probes.csv")
        if not os.path.exists(path):
            continue
        pr = np.genfromtxt(path, delimiter=",", names=True)
        gauge = "H4c" if "H4c" in pr.dtype.names else "H4"
        if gauge not in pr.dtype.names:
            continue
        t, h = pr["time"], pr[gauge]
        # 0.1-0.7 s, within what the run covers at every shift tried (no samples of a clamped, extrapolated level)
        window = (te > 0.1) & (te < min(0.7, t[-1] - 0.06))
        rms = lambda s: float(np.sqrt(np.mean((np.interp(te[window] + s, t, h) - he[window]) ** 2)))  # noqa: E731
        best = min(np.arange(-0.06, 0.0601, 0.002), key=rms)
        print("| %s (%s) | %.3f | %.3f | %.3f | %+.3f | %.4f | %.4f |" % ((os.path.basename(os.path.normpath(run)), gauge)
              + tuple(drop_times(t, h)) + (best, rms(best), rms(0.0))))


def arrivals(run):
    prm = parameters(os.path.join(run, "parameters.xml"))
    d0 = float(prm["Scene/Particle Spacing"])
    dim = int(prm["Dimension"])
    first = {}
    for path in sorted(glob.glob(os.path.join(run, "snapshots", "particles_*.h5"))):
        with h5py.File(path, "r") as f:
            t = float(f.attrs["time"])
            fluid = f["kind"][:] == 0
            x = f["position"][:][fluid]
        if len(x) == 0:
            continue
        line = np.ones(len(x), bool) if dim == 2 else np.abs(x[:, 1] - 0.5) < 0.5 * d0
        for name, xg, _ in GAUGES:
            col = line & (np.abs(x[:, 0] - xg) < 0.5 * d0)
            if name + " 2 cm" not in first and col.any() and x[col, dim - 1].max() + 0.5 * d0 >= 0.02 - 1e-9:
                first[name + " 2 cm"] = t
            if name + " tip" not in first and x[:, 0].min() - 0.5 * d0 <= xg:
                first[name + " tip"] = t
    return d0, dim, first


DOOR, HEIGHT = 1.992, 0.55  # the reservoir's face at t = 0 and its depth (the case sheet)
MARTIN_MOYCE = os.path.join(HERE, "..", "test", "data", "martin_moyce", "surge_front_a2.25in.dat")


def scaled(runs):
    """The front on one clock for the three: its distance from the door over the depth H, at T = t sqrt(g / H).
    MARIN: the first rise of 2 mm at H3 and H2 (the film ahead of the 2 cm level). Martin & Moyce (a = 2.25 in,
    the column 2a high: H = 2a, so their T' = t sqrt(2 g / a) = 2 T and their Z = x / a puts the front (Z - 1) / 2
    H from the door). The runs: the fluid's smallest x less d0/2 (the "tip"), interpolated between snapshots."""
    g = 9.81
    exp = np.loadtxt(MEASURED, skiprows=1)
    points = []
    for col, xg in ((9, 1.488), (10, 0.992)):  # H3, H2 by position (README's column caveat)
        h = exp[:, col] - exp[:50, col].mean()
        points.append((exp[np.argmax(h > 0.002), 0] * np.sqrt(g / HEIGHT), (DOOR - xg) / HEIGHT))
    mm = np.loadtxt(MARTIN_MOYCE) if os.path.exists(MARTIN_MOYCE) else None
    tracks = []
    for run in runs:
        prm = parameters(os.path.join(run, "parameters.xml"))
        d0 = float(prm["Scene/Particle Spacing"])
        t, x = [], []
        for path in sorted(glob.glob(os.path.join(run, "snapshots", "particles_*.h5"))):
            with h5py.File(path, "r") as f:
                fluid = f["kind"][:] == 0
                t.append(float(f.attrs["time"]))
                x.append((DOOR - (f["position"][:][fluid][:, 0].min() - 0.5 * d0)) / HEIGHT)
        tracks.append((os.path.basename(os.path.normpath(run)), np.array(t) * np.sqrt(g / HEIGHT), np.array(x)))
    print("\n| T = t sqrt(g/H) | MARIN (2 mm) x/H | Martin & Moyce x/H | " +
          " | ".join(name + " x/H" for name, _, _ in tracks) + " |")
    print("|---|---|---|" + "---|" * len(tracks))
    for T, xm in points:
        mmx = "%.3f" % ((np.interp(2 * T, mm[:, 0], mm[:, 1]) - 1) / 2) if mm is not None else "-"
        runs_x = ["%.3f" % np.interp(T, tt, xx) if tt.size and tt[-1] >= T else "-" for _, tt, xx in tracks]
        print("| %.3f | %.3f | %s | %s |" % (T, xm, mmx, " | ".join(runs_x)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--reservoir", action="store_true", help="also the reservoir gauge H4 of 3D runs")
    ap.add_argument("--scaled", action="store_true",
                    help="also the runs' fronts, MARIN's and Martin & Moyce's on one clock, T = t sqrt(g/H)")
    args = ap.parse_args()
    print("| run | D | d0 [m] | H3 2 cm [s] | H3 tip [s] | H2 2 cm [s] | H2 tip [s] |")
    print("|---|---|---|---|---|---|---|")
    print("| experiment | 3 | - | %.3f | - | %.3f | - |" % (GAUGES[0][2], GAUGES[1][2]))
    for run in args.runs:
        d0, dim, first = arrivals(run)
        cell = lambda k: "%.3f" % first[k] if k in first else "not reached"  # noqa: E731
        print("| %s | %d | %g | %s | %s | %s | %s |" % (os.path.basename(os.path.normpath(run)), dim, d0,
              cell("H3 2 cm"), cell("H3 tip"), cell("H2 2 cm"), cell("H2 tip")))
    if args.reservoir:
        reservoir(args.runs)
    if args.scaled:
        scaled(args.runs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
