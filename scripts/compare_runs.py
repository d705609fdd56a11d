#!/usr/bin/python3
"""Is a run the same simulation as a reference run (the same case on another number of MPI ranks)?

  scripts/compare_runs.py REFERENCE RUN [--steps 50] [--probe-tol 1e-5] [--scale PA]

- steps.csv: the same number of steps, and the same fluid particle count at every step of both runs (a
  particle lost or duplicated by a migration shows here at once); with --count-steps N, over the first N
  steps only (a violent flow's runs part at round-off after an impact: the splash then sets dt and the
  moment a droplet leaves the tank, on one rank with 1 or 2 threads as much as on 2 ranks);
- probes.csv: every probe at every one of the first --steps steps within --probe-tol times --scale (by default
  the largest |value| of that probe in the reference over those steps) of the reference, NaN where it is NaN;
- it prints the largest difference of each probe over the first --steps steps and over the whole run (the
  runs drift apart at round-off and a chaotic flow amplifies it: the later figure is reported, not asserted).
Exit status 1 when a check fails.
"""
import argparse
import csv
import math
import sys


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    # A torn last line (a killed run) would be shorter than the header: not a row.
    body = [r for r in body if len(r) == len(header)]
    return header, body


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reference")
    ap.add_argument("run")
    ap.add_argument("--steps", type=int, default=50, help="steps over which the probes must agree")
    ap.add_argument("--probe-tol", type=float, default=1e-5, help="allowed difference, relative to --scale")
    ap.add_argument("--count-steps", type=int, default=None,
                    help="assert equal fluid counts over the first this many steps only (default: every step, and "
                         "the same number of steps)")
    ap.add_argument("--scale", type=float, default=None, help="absolute scale of the probes (default: per probe)")
    a = ap.parse_args()
    ok = True

    sh_ref, st_ref = read_csv(f"{a.reference}/steps.csv")
    sh_run, st_run = read_csv(f"{a.run}/steps.csv")
    fi_ref, fi_run = sh_ref.index("fluid"), sh_run.index("fluid")
    counts = [(int(r[0]), int(r[fi_ref]), int(s[fi_run])) for r, s in zip(st_ref, st_run)]
    bad = [c for c in counts if c[1] != c[2]]
    whole = a.count_steps is None
    upto = len(counts) if whole else min(a.count_steps, len(counts))
    if whole and len(st_ref) != len(st_run):
        print(f"FAIL: {len(st_run)} steps against {len(st_ref)} in the reference")
        ok = False
    elif len(st_ref) != len(st_run):
        print(f"note: {len(st_run)} steps against {len(st_ref)} in the reference (not asserted: --count-steps)")
    bad_early = [c for c in bad if c[0] <= upto]
    if bad_early:
        step, want, got = bad_early[0]
        print(f"FAIL: fluid particles differ at {len(bad_early)} of the first {upto} steps, first at step {step}: "
              f"{got} against {want}")
        ok = False
    else:
        print(f"fluid particles equal at all of the first {upto} steps ({counts[0][1]} at step 1, "
              f"{counts[upto - 1][1]} at step {upto})")
    if bad and not bad_early:
        print(f"note: they differ later, first at step {bad[0][0]} ({bad[0][2]} against {bad[0][1]})")

    ph_ref, pr_ref = read_csv(f"{a.reference}/probes.csv")
    ph_run, pr_run = read_csv(f"{a.run}/probes.csv")
    if ph_ref != ph_run:
        print(f"FAIL: probe columns differ: {ph_run} against {ph_ref}")
        return 1
    n = min(len(pr_ref), len(pr_run))
    # probes.csv has one row after each step.
    early = min(a.steps, n)
    for c, name in enumerate(ph_ref[1:], start=1):
        ref = [float(r[c]) for r in pr_ref[:n]]
        run = [float(r[c]) for r in pr_run[:n]]
        finite = [v for v in ref[:early] if not math.isnan(v)]
        scale = a.scale if a.scale else (max(abs(v) for v in finite) if finite else 1.0)
        scale = scale if scale > 0 else 1.0

        def worst(upto):
            m = 0.0
            for x, y in zip(ref[:upto], run[:upto]):
                if math.isnan(x) != math.isnan(y):
                    return math.inf
                if not math.isnan(x):
                    m = max(m, abs(x - y))
            return m

        w_early, w_all = worst(early), worst(n)
        verdict = "ok" if w_early <= a.probe_tol * scale else "FAIL"
        ok = ok and verdict == "ok"
        print(f"{verdict}: probe {name}: largest difference {w_early:.3g} ({w_early / scale:.2e} of {scale:.4g}) over "
              f"the first {early} steps (allowed {a.probe_tol:.1e}); {w_all:.3g} ({w_all / scale:.2e}) over "
              f"all {n} steps")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
