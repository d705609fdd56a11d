#!/usr/bin/python3
"""Summary of an ensemble of SPHERIC Test 2 runs (scripts/spheric_ensemble.sh): per run and over the runs.

  scripts/spheric_ensemble_summary.py NAME N [--until T]

Reads out/ensemble/NAME-seed1..N (NAME = VARIANT-SCHEME[-TAG], as scripts/spheric_ensemble.sh names them) and prints, per run, what scripts/compare_spheric.py measures: the
smoothed (5 ms) and raw P1 peak, the P1 first impact (first time above 1 kPa), the fronts at H3 and H2 (first
height of one particle layer), the RMS height differences at H2 and H3 over 0..T (T = --until, or the run's
end when it stopped earlier), and the fastest fluid particle of the run (steps.csv's max_speed) and when: the
flow itself moves at about 5 m/s, so a particle far faster was kicked by a pressure spike. Then the mean, sample standard deviation, minimum and maximum of each over the
runs that reached T, beside the measured value; a run that stopped earlier (a blow-up: its log says why) is
listed with its measures up to the stop and left out of the statistics.
"""
import argparse
import csv
import os
import re
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
KEYS = ["P1 smoothed peak [Pa]", "P1 raw peak [Pa]", "P1 first impact [s]", "H3 front [s]", "H2 front [s]",
        "H3 RMS [m]", "H2 RMS [m]", "fastest particle [m/s]", "at t [s]"]
# the experiment's (test/data/spheric_test2): P1 above 1 kPa, H3 and H2 (the drawing's names) above 2 cm
MEASURED = {"P1 smoothed peak [Pa]": 11239.0, "P1 first impact [s]": 0.394, "H3 front [s]": 0.218,
            "H2 front [s]": 0.368}


def measures(run, until):
    out = subprocess.run([sys.executable, os.path.join(HERE, "compare_spheric.py"), "/tmp/spheric-ensemble-plots",
                          run, "--until", str(until)], capture_output=True, text=True).stdout
    rms_span = re.search(r"RMS diff 0-([0-9.]+) s", out)
    p1 = re.search(r"\| P1 \| ([0-9.na]+) \([0-9.]+\) \| ([0-9.]+) Pa \| ([0-9.]+) Pa", out)
    rows = {h: re.search(r"\| %s \| ([0-9.na]+) \([0-9.na]+\) \| \| max [0-9.]+ m \([0-9.]+ m\) \| ([0-9.]+) m" % h, out)
            for h in ("H3", "H2")}
    if not (p1 and rms_span and all(rows.values())):
        return None, None
    m = {"P1 smoothed peak [Pa]": float(p1.group(3)), "P1 raw peak [Pa]": float(p1.group(2)),
         "P1 first impact [s]": float(p1.group(1)),
         "H3 front [s]": float(rows["H3"].group(1)), "H2 front [s]": float(rows["H2"].group(1)),
         "H3 RMS [m]": float(rows["H3"].group(2)), "H2 RMS [m]": float(rows["H2"].group(2))}
    with open(os.path.join(run, "steps.csv")) as f:
        rows = list(csv.DictReader(f))
    speeds = np.array([float(r["max_speed"]) for r in rows])
    k = int(np.argmax(speeds))
    m["fastest particle [m/s]"] = float(speeds[k])
    m["at t [s]"] = float(rows[k]["time"])
    return m, float(rms_span.group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("name")
    ap.add_argument("n", type=int)
    ap.add_argument("--until", type=float, default=1.0)
    args = ap.parse_args()
    keys = KEYS
    table = {k: [] for k in keys}
    stopped = []
    print("| run | span [s] | " + " | ".join(keys) + " |")
    print("|---|---|" + "---|" * len(keys))
    for k in range(1, args.n + 1):
        run = "out/ensemble/%s-seed%d" % (args.name, k)
        m, span = measures(run, args.until)
        if m is None:
            print("| seed %d | (no probes or incomplete: %s) |" % (k, run))
            continue
        if span < args.until * 0.999:  # a blow-up: its measures are listed, not averaged
            stopped.append(k)
            print("| seed %d | **stopped at %.4g s** | " % (k, span) + " | ".join("%.4g" % m[key] for key in keys) + " |")
            continue
        for key in keys:
            table[key].append(m[key])
        print("| seed %d | 0-%.3g | " % (k, span) + " | ".join("%.4g" % m[key] for key in keys) + " |")
    for name, fn in (("mean", np.mean), ("std", lambda v: np.std(v, ddof=1) if len(v) > 1 else 0.0),
                     ("min", np.min), ("max", np.max)):
        print("| %s | | " % name + " | ".join("%.4g" % fn(np.array(table[key])) if table[key] else "-"
                                              for key in keys) + " |")
    print("| measured | | " + " | ".join("%.4g" % MEASURED[key] if key in MEASURED else "-" for key in keys) + " |")
    print("\n%d of %d runs reached t = %g s%s" % (len(table[keys[0]]), args.n, args.until,
                                               "; stopped early: seed " + ", ".join(map(str, stopped)) if stopped else ""))
    return 0 if table[keys[0]] else 1


if __name__ == "__main__":
    sys.exit(main())
