#!/usr/bin/env bash
# The step of two builds on the same case, alternating, REPEAT runs each per thread count: the median over
# steps 2-STEPS of each run (the whole step and its components), then the median over runs, and the ratio
# NEW / OLD. Default case: SPHERIC Test 2 at d0 = 0.02 m (176,646 particles), CMPS-HS-HL with collisions, the
# case's PPE tolerance; THREADS (default "2") lists the thread counts, e.g. THREADS="2 1". CASE_SCHEME=1 runs the
# case's own scheme instead (CMPS-HS-HL + collisions + CMPS's term in the PPE, input/dambreak/spheric-test2.xml).
#   bash scripts/compare_builds.sh OLD_MPSFLOW NEW_MPSFLOW [REPEAT] [STEPS]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
OLD="$1"; NEW="$2"; REPEAT="${3:-3}"; STEPS="${4:-25}"; THREADS="${THREADS:-2}"
for r in $(seq "$REPEAT"); do
  for t in $THREADS; do
    for which in old new; do
      bin=$OLD; [ "$which" = new ] && bin=$NEW
      scheme=(--scheme input/schemes/cmps-hs-hl.xml --set Scheme/Collision/Enabled=true)
      [ "${CASE_SCHEME:-0}" = 1 ] && scheme=()
      OMP_NUM_THREADS=$t OMP_PROC_BIND=spread OMP_PLACES=threads "$bin" input/dambreak/spheric-test2.xml \
        "${scheme[@]}" --set "Time/Maximum Steps=$STEPS" \
        --set "Output/Snapshot Interval=0" --set "Output/Directory=out/compare-builds/$which-t$t-$r" > /dev/null
    done
  done
done
/usr/bin/python3 - "$REPEAT" $THREADS <<'PY'
import csv, statistics, sys
rep, threads = int(sys.argv[1]), sys.argv[2:]
cols = ["t_neighbor", "t_operators", "t_pinning", "t_assembly", "t_matrix", "t_preconditioner", "t_solve", "t_output", "t_step"]
def medians(path):
    rows = list(csv.DictReader(open(path)))[1:]  # steps 2.. (the first builds everything once)
    return {c: statistics.median(float(r[c]) for r in rows) for c in cols}
print("| threads | build | " + " | ".join(c[2:] for c in cols) + " | step of each run |")
print("|---|---|" + "---|" * (len(cols) + 1))
step = {}
for t in threads:
    for which in ("old", "new"):
        runs = [medians(f"out/compare-builds/{which}-t{t}-{r}/steps.csv") for r in range(1, rep + 1)]
        med = {c: statistics.median(run[c] for run in runs) for c in cols}
        step[(t, which)] = med["t_step"]
        print(f"| {t} | {which} | " + " | ".join(f"{med[c]:.4f}" for c in cols) + " | " +
              ", ".join(f"{run['t_step']:.4f}" for run in runs) + " |")
for t in threads:
    print(f"threads {t}: new / old (whole step) = {step[(t, 'new')] / step[(t, 'old')]:.3f}")
if "1" in threads and "2" in threads:
    for which in ("old", "new"):
        print(f"{which}: 1 -> 2 threads on the whole step = {step[('1', which)] / step[('2', which)]:.2f}x")
PY
