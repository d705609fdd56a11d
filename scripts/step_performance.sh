#!/usr/bin/env bash
# Performance of the step on SPHERIC Test 2 at d0 = 0.02 m (176,646 particles): N steps from t = 0 for each
# variant, then the median per component over the steps (from steps.csv). Variants: 2 threads and 1 thread,
# with and without skipping idle solids, reordering every step and every 10 steps, and 2 and 1 threads at the
# PPE tolerance 1e-10 (the reference solve of issue 5's P1 criterion; the case's own tolerance is 1e-6).
#   bash scripts/step_performance.sh [STEPS] [SCHEME]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
STEPS="${1:-30}"; SCHEME="${2:-cmps-hs-hl}"
MPSFLOW="${MPSFLOW_BUILD:-$here/build}/apps/mpsflow"
ROOT=out/performance
run() {  # name threads extra-args...
  local name=$1 threads=$2; shift 2
  OMP_NUM_THREADS=$threads OMP_PROC_BIND=spread OMP_PLACES=threads "$MPSFLOW" input/dambreak/spheric-test2.xml \
    --scheme "input/schemes/$SCHEME.xml" --set Scheme/Collision/Enabled=true --set "Time/Maximum Steps=$STEPS" \
    --set "Output/Snapshot Interval=0" --set "Output/Directory=$ROOT/$name" "$@" > /dev/null
}
run t2 2
run t1 1
run t2-all-solids 2 --set "Neighbor Search/Skip Idle Solids=false"
run t2-reorder10 2 --set "Neighbor Search/Reorder Interval=10"
tol="Linear Solver/Solver Parameters/Convergence Tolerance=1e-10"
run t2-tol1e-10 2 --set "$tol"
run t1-tol1e-10 1 --set "$tol"
/usr/bin/python3 - "$ROOT" t2 t1 t2-all-solids t2-reorder10 t2-tol1e-10 t1-tol1e-10 <<'PY'
import csv, json, statistics, sys
root, names = sys.argv[1], sys.argv[2:]
cols = ["t_neighbor", "t_operators", "t_pinning", "t_assembly", "t_matrix", "t_preconditioner", "t_solve", "t_output", "t_step"]
print("| variant | threads | particles | unknowns | PPE it | " + " | ".join(c[2:] for c in cols) +
      " | particle-steps/s (step) | (step - solve) |")
print("|---|---|---|---|---|" + "---|" * len(cols) + "---|---|")
for n in names:
    rows = list(csv.DictReader(open("%s/%s/steps.csv" % (root, n))))[1:]  # drop step 1 (first-touch)
    s = json.load(open("%s/%s/summary.json" % (root, n)))
    med = {c: statistics.median(float(r[c]) for r in rows) for c in cols}
    unk = statistics.median(int(r["unknowns"]) for r in rows)
    it = statistics.median(int(r["ppe_iterations"]) for r in rows)
    N = s["particles"]["total"]
    print("| %s | %d | %d | %d | %d | %s | %.3g | %.3g |" % (n, s["threads"], N, unk, it,
          " | ".join("%.4f" % med[c] for c in cols), N / med["t_step"], N / (med["t_step"] - med["t_solve"])))
PY
