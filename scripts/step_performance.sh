#!/usr/bin/env bash
# Performance of the step on SPHERIC Test 2 at d0 = 0.02 m (176,646 particles): N steps from t = 0 for each
# variant, then the median per component over the steps (from steps.csv) and over REPEAT runs (env, default 1;
# the runs of all variants alternate). Variants: 2 threads and 1 thread, with and without skipping idle solids,
# reordering every step and every 10 steps, and 2 and 1 threads at the PPE tolerance 1e-10 (the reference solve
# of issue 5's P1 criterion; the case's own tolerance is 1e-6); VARIANTS (env) picks some, e.g. VARIANTS="t2 t1".
#   bash scripts/step_performance.sh [STEPS] [SCHEME]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
STEPS="${1:-30}"; SCHEME="${2:-cmps-hs-hl}"
MPSFLOW="${MPSFLOW_BUILD:-$here/build}/apps/mpsflow"
ROOT=out/performance
REPEAT="${REPEAT:-1}"
VARIANTS="${VARIANTS:-t2 t1 t2-all-solids t2-reorder10 t2-tol1e-10 t1-tol1e-10}"
run() {  # name threads extra-args...
  local name=$1 threads=$2; shift 2
  OMP_NUM_THREADS=$threads OMP_PROC_BIND=spread OMP_PLACES=threads "$MPSFLOW" input/dambreak/spheric-test2.xml \
    --scheme "input/schemes/$SCHEME.xml" --set Scheme/Collision/Enabled=true --set "Time/Maximum Steps=$STEPS" \
    --set "Output/Snapshot Interval=0" --set "Output/Directory=$ROOT/$name" "$@" > /dev/null
}
tol="Linear Solver/Solver Parameters/Convergence Tolerance=1e-10"
variant() {  # name
  case "$1" in
    t2) run "$2" 2 ;;
    t1) run "$2" 1 ;;
    t2-all-solids) run "$2" 2 --set "Neighbor Search/Skip Idle Solids=false" ;;
    t2-reorder10) run "$2" 2 --set "Neighbor Search/Reorder Interval=10" ;;
    t2-tol1e-10) run "$2" 2 --set "$tol" ;;
    t1-tol1e-10) run "$2" 1 --set "$tol" ;;
    *) echo "step_performance.sh: unknown variant '$1' (valid: t2 t1 t2-all-solids t2-reorder10 t2-tol1e-10 t1-tol1e-10)" >&2; exit 2 ;;
  esac
}
for r in $(seq "$REPEAT"); do
  for v in $VARIANTS; do variant "$v" "$v-$r"; done
done
/usr/bin/python3 - "$ROOT" "$REPEAT" $VARIANTS <<'PY'
import csv, json, statistics, sys
root, rep, names = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
cols = ["t_neighbor", "t_operators", "t_pinning", "t_assembly", "t_matrix", "t_preconditioner", "t_solve", "t_output", "t_step"]
print("| variant | threads | particles | unknowns | PPE it | " + " | ".join(c[2:] for c in cols) +
      " | particle-steps/s (step) | (step - solve) | step of each run |")
print("|---|---|---|---|---|" + "---|" * len(cols) + "---|---|---|")
for n in names:
    runs = []
    for r in range(1, rep + 1):
        rows = list(csv.DictReader(open("%s/%s-%d/steps.csv" % (root, n, r))))[1:]  # drop step 1 (first-touch)
        s = json.load(open("%s/%s-%d/summary.json" % (root, n, r)))
        med = {c: statistics.median(float(row[c]) for row in rows) for c in cols}
        med["unknowns"] = statistics.median(int(row["unknowns"]) for row in rows)
        med["it"] = statistics.median(int(row["ppe_iterations"]) for row in rows)
        runs.append((med, s))
    med = {c: statistics.median(m[c] for m, _ in runs) for c in cols + ["unknowns", "it"]}
    s = runs[0][1]
    N = s["particles"]["total"]
    print("| %s | %d | %d | %d | %d | %s | %.3g | %.3g | %s |" % (n, s["threads"], N, med["unknowns"], med["it"],
          " | ".join("%.4f" % med[c] for c in cols), N / med["t_step"], N / (med["t_step"] - med["t_solve"]),
          ", ".join("%.4f" % m["t_step"] for m, _ in runs)))
PY
