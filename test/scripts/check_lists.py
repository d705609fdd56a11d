#!/usr/bin/env python3
"""A run with Verlet lists (Neighbor Search/Skin > 0): it completed (with Neighbor Search/Verify Lists on, any
list that differs from brute force fails the run at that step, naming it), and the skin paid: at least
--min-reuse of the steps filtered their lists from earlier candidates instead of searching again.
  check_lists.py RUN_DIR [--min-reuse F]"""
import argparse
import json
import sys

ap = argparse.ArgumentParser()
ap.add_argument("run")
ap.add_argument("--min-reuse", type=float, default=0.3)
a = ap.parse_args()
s = json.load(open(a.run + "/summary.json"))
lists = s["neighbor_lists"]
total = lists["builds"] + lists["reuses"]
share = lists["reuses"] / total if total else 0.0
print("status: %s; %d steps; neighbour lists: %d builds, %d reuses (%.0f %% reused), %d builds in two passes"
      % (s["status"], s["steps"], lists["builds"], lists["reuses"], 100 * share, lists.get("second_passes", -1)))
ok = s["status"] == "completed" and s["steps"] > 0 and share >= a.min_reuse
if not ok:
    print("FAIL: the run must complete with at least %.0f %% of its lists reused" % (100 * a.min_reuse))
sys.exit(0 if ok else 1)
