#!/usr/bin/env bash
# The step of two builds on the same case, alternating, REPEAT runs each: median t_step over steps 2-STEPS of
# each run, then the median over runs, and the ratio NEW / OLD. Default case: SPHERIC Test 2 at d0 = 0.02 m
# (176,646 particles), CMPS-HS-HL with collisions, 2 threads, the case's PPE tolerance.
#   bash scripts/compare_builds.sh OLD_MPSFLOW NEW_MPSFLOW [REPEAT] [STEPS]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
OLD="$1"; NEW="$2"; REPEAT="${3:-3}"; STEPS="${4:-25}"
for r in $(seq "$REPEAT"); do
  for which in old new; do
    bin=$OLD; [ "$which" = new ] && bin=$NEW
    OMP_NUM_THREADS=2 OMP_PROC_BIND=spread OMP_PLACES=threads "$bin" input/dambreak/spheric-test2.xml \
      --scheme input/schemes/cmps-hs-hl.xml --set Scheme/Collision/Enabled=true --set "Time/Maximum Steps=$STEPS" \
      --set "Output/Snapshot Interval=0" --set "Output/Directory=out/compare-builds/$which-$r" > /dev/null
  done
done
/usr/bin/python3 - "$REPEAT" <<'PY'
import csv, statistics, sys
rep = int(sys.argv[1])
def step_median(path):
    rows = list(csv.DictReader(open(path)))[1:]  # steps 2.. (the first builds everything once)
    return statistics.median(float(r["t_step"]) for r in rows)
med = {}
for which in ("old", "new"):
    runs = [step_median(f"out/compare-builds/{which}-{r}/steps.csv") for r in range(1, rep + 1)]
    med[which] = statistics.median(runs)
    print(f"{which}: median step {med[which]:.4f} s (runs: " + ", ".join(f"{v:.4f}" for v in runs) + ")")
print(f"new / old = {med['new'] / med['old']:.3f}")
PY
