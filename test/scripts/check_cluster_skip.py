#!/usr/bin/env python3
"""The isolated-cluster search's skip in a run's steps.csv (PressurePoisson::cluster_tops, issue 13).

A step whose cluster_tops is 0 has no row that could top a cluster touching no Dirichlet particle, so the run
skips the search there. Checks that the skip happens in at least --min-skipped of the steps (a certificate that
never proves anything would pass every other test), and that no step pinned a cluster where cluster_tops was
0 (under MPSFLOW_TEST_CLUSTER_SKIP=1, as ctest runs, the run searches anyway and would have stopped there).

    check_cluster_skip.py RUN [--min-skipped 0.9] [--pins-every-step]

--pins-every-step: a scene with an isolated cluster at every step (a closed, full tank): every step must have
searched and pinned, i.e. the proof never skipped a step it could not.
"""
import argparse
import csv
import os
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--min-skipped", type=float, default=0.9, help="least share of steps with cluster_tops = 0")
    ap.add_argument("--pins-every-step", action="store_true", help="every step must pin a cluster")
    a = ap.parse_args()
    path = os.path.join(a.run, "steps.csv")
    rows = list(csv.DictReader(open(path)))
    if not rows or "cluster_tops" not in rows[0]:
        sys.exit(f"FAIL: {path}: no steps, or no cluster_tops column")
    tops = [int(r["cluster_tops"]) for r in rows]
    pinned = [int(r["pinned_clusters"]) for r in rows]
    skipped = sum(t == 0 for t in tops)
    with_pins = sum(p > 0 for p in pinned)
    missed = [int(r["step"]) for r, t, p in zip(rows, tops, pinned) if t == 0 and p > 0]
    share = skipped / len(rows)
    print(f"{path}: {len(rows)} steps, the search skipped in {skipped} ({share:.1%}), clusters pinned in {with_pins}, "
          f"candidate rows per searched step at most {max(tops)}")
    ok = True
    if missed:
        print(f"FAIL: pinned where cluster_tops = 0 at steps {missed[:10]}")
        ok = False
    if share < a.min_skipped:
        print(f"FAIL: the search skipped in {share:.1%} of the steps, below {a.min_skipped:.0%}")
        ok = False
    if a.pins_every_step and with_pins != len(rows):
        print(f"FAIL: clusters pinned in {with_pins} of {len(rows)} steps, expected every step")
        ok = False
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
