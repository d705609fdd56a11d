#!/usr/bin/python3
"""Checks what scripts/benchmark.py could get wrong, by recomputing its figures from the runs' own files.

  check_benchmark.py OUT

OUT holds a hydrostatic benchmark with at least two completed runs at different PPE tolerances. For every run the
error against the analytical pressure and the error against the finest run are recomputed here, independently
of benchmark.py's helpers (parameters.xml read with ElementTree, probes.csv with csv, the designed gravity
written out again), and must match the CSV to 1e-9; the finest run's error against itself is 0, and a run with a
looser tolerance must differ from it (an error above 1e-6 of rho g h_A), so that a harness comparing a run
with itself, or the wrong pair, fails.
"""
import csv
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np


def params(path):
    out = {}

    def walk(node, prefix):
        for child in node:
            name = child.get("name")
            if child.tag == "ParameterList":
                walk(child, prefix + name + "/")
            elif child.tag == "Parameter":
                out[prefix + name] = child.get("value")
    walk(ET.parse(path).getroot(), "")
    return out


def vec(text):
    return [float(v) for v in text.strip("{} ").split(",")]


def probe(run):
    rows = list(csv.DictReader(open(os.path.join(run, "probes.csv"))))
    return np.array([float(r["time"]) for r in rows]), np.array([float(r["A"]) for r in rows])


def main():
    out = sys.argv[1]
    rows = [r for r in csv.DictReader(open(os.path.join(out, "benchmark.csv"))) if r["status"] == "completed"]
    ok = len(rows) >= 2 and len(set(r["tolerance"] for r in rows)) >= 2
    print(("ok   " if ok else "FAIL ") + "%d completed runs at tolerances %s" % (len(rows), sorted(set(r["tolerance"] for r in rows))))
    finest = min(rows, key=lambda r: (float(r["d0"]), float(r["tolerance"])))
    ref_dir = os.path.join(out, "runs", finest["name"])
    tr, pr = probe(ref_dir)
    for r in rows:
        run = os.path.join(out, "runs", r["name"])
        prm = params(os.path.join(run, "parameters.xml"))
        dim = int(prm["Dimension"])
        g = abs(vec(prm["Scene/Gravity/Acceleration"])[dim - 1])
        rho = float(prm["Fluid/Density"])
        h = vec(prm["Scene/Water/Upper Corner"])[dim - 1]
        z = vec(prm["Probes/A/Position"])[dim - 1]
        T, a, c = (float(prm["Scene/Gravity/" + k]) for k in ("Period", "Amplitude Ratio", "Growth Rate"))
        scale = rho * g * (h - z)
        t, p = probe(run)
        exact = rho * g * (1 + a * np.sin(2 * math.pi * t / T) * np.exp(c * math.pi * t / T)) * (h - z)
        sel = t <= 0.245 + 1e-12
        err = math.sqrt(np.mean((p[sel] - exact[sel]) ** 2)) / scale
        sel_r = tr <= min(0.245, tr[-1])
        vs = math.sqrt(np.mean((np.interp(tr[sel_r], t, p) - pr[sel_r]) ** 2)) / scale
        e_csv, vs_csv = float(r["error"]), float(r["error_vs_finest"])
        good = abs(err - e_csv) <= 1e-9 * max(err, 1e-12) + 1e-15
        print(("ok   " if good else "FAIL ") + "%s: error against the analytical pressure %.6g, recomputed %.6g" % (r["name"], e_csv, err))
        ok = ok and good
        good = abs(vs - vs_csv) <= 1e-9 * max(vs, 1e-12) + 1e-15 and r["finest_run"] == finest["name"]
        print(("ok   " if good else "FAIL ") + "%s: error against %s %.6g, recomputed %.6g" % (r["name"], r["finest_run"], vs_csv, vs))
        ok = ok and good
        if r is finest:
            good = vs_csv == 0.0
            print(("ok   " if good else "FAIL ") + "the finest run against itself: %g" % vs_csv)
        else:
            good = vs_csv > 1e-6
            print(("ok   " if good else "FAIL ") + "a looser run differs from the finest: %.3g > 1e-6" % vs_csv)
        ok = ok and good
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
