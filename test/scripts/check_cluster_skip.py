#!/usr/bin/env python3
"""The isolated-cluster search's skip in a run's steps.csv (PressurePoisson::cluster_tops, issue 13).

A step whose cluster_tops is 0 has no row that could top a cluster touching no Dirichlet particle, so the run
skips the search there. Checks that the skip happens in at least --min-skipped of the steps (a certificate that
never proves anything would pass every other test), and that no step pinned a cluster where cluster_tops was
0 (under MPSFLOW_TEST_CLUSTER_SKIP=1, as ctest runs, the run searches anyway and would have stopped there).

    check_cluster_skip.py RUN [--min-skipped 0.9] [--pins-where-needed]

--pins-where-needed: a scene whose fluid is one isolated cluster (a closed, full tank): every step with no
Dirichlet particle but its pins (dirichlet = pinned_clusters, i.e. none by the surface rule) must have searched
and pinned, or its matrix would be singular; and some step must have.
"""
import argparse
import csv
import os
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--min-skipped", type=float, default=0.9, help="least share of steps with cluster_tops = 0")
    ap.add_argument("--pins-where-needed", action="store_true",
                    help="every step with no Dirichlet particle but its pins must have pinned one")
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
    if a.pins_where_needed:
        needed = [int(r["step"]) for r in rows if int(r["dirichlet"]) == int(r["pinned_clusters"])]
        unpinned = [int(r["step"]) for r in rows
                    if int(r["dirichlet"]) == int(r["pinned_clusters"]) and int(r["pinned_clusters"]) == 0]
        print(f"steps with no Dirichlet particle but the pins: {len(needed)}")
        if unpinned or with_pins == 0:
            print(f"FAIL: no pin where one was needed (steps {unpinned[:10]}) or none at all")
            ok = False
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
