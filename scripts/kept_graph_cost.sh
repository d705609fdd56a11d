#!/usr/bin/env bash
# What a PPE graph kept between Verlet list rebuilds would cost CG (issue 13, item 2): the graph has to hold
# every pair within re + skin, so between rebuilds the matrix carries explicit zeros for the pairs beyond re.
# This builds the current commit with scripts/experiments/ppe-padding.patch (a git worktree under WORKTREE,
# default /tmp/mpsflow-ppe-padding; its own build folder, the same Trilinos), which assembles the exact PPE
# over a list searched at re + skin (MPSFLOW_PAD = skin in d0), the entries beyond re zero: the same system,
# the same CG iterations, the kept graph's matrix. Then SPHERIC Test 2 at d0 = 0.02 m (the case's scheme),
# STEPS steps from t = 0 for each skin, the skins alternating, REPEAT rounds, 2 threads; medians over steps
# 2-STEPS and then over the rounds.
#   bash scripts/kept_graph_cost.sh [REPEAT=3] [STEPS=50] [SKINS="0.25 0.5"]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
REPEAT="${1:-3}"; STEPS="${2:-50}"; SKINS="${3:-0.25 0.5}"
WT="${WORKTREE:-/tmp/mpsflow-ppe-padding}"
OUT="${OUT:-$here/out/kept-graph-cost}"
git -C "$here" worktree remove --force "$WT" 2>/dev/null || rm -rf "$WT"
git -C "$here" worktree prune
git -C "$here" worktree add --detach "$WT" HEAD > /dev/null
git -C "$WT" apply "$here/scripts/experiments/ppe-padding.patch"
MPSFLOW_BUILD="$WT/build" bash "$WT/scripts/build.sh"
bin="$WT/build/apps/mpsflow"
mkdir -p "$OUT"
for r in $(seq "$REPEAT"); do
  for s in 0 $SKINS; do
    # skin 0: the exact matrix (the patch's path off); 1e-9 d0 would give the same entries through the padding
    env_pad=(); [ "$s" != 0 ] && env_pad=(MPSFLOW_PAD="$s")
    env "${env_pad[@]}" MPSFLOW_PAD_REPORT=1 OMP_NUM_THREADS=2 OMP_PROC_BIND=spread OMP_PLACES=threads "$bin" \
      input/dambreak/spheric-test2.xml --set "Time/Maximum Steps=$STEPS" --set "Output/Snapshot Interval=0" \
      --set "Output/Directory=$OUT/skin$s-r$r" > "$OUT/skin$s-r$r.log" 2>&1
    echo "[kept-graph-cost] round $r, skin $s d0: $(grep -h "PPE at step 10" "$OUT/skin$s-r$r.log" || echo 'exact matrix')"
  done
done
git -C "$here" worktree remove --force "$WT"
/usr/bin/python3 - "$OUT" "$REPEAT" 0 $SKINS <<'PY'
import csv, re, statistics, sys
out, rep, skins = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
cols = ["ppe_iterations", "t_assembly", "t_matrix", "t_preconditioner", "t_solve", "t_step"]
def medians(path):
    rows = list(csv.DictReader(open(path)))[1:]
    return {c: statistics.median(float(r[c]) for r in rows) for c in cols}
def entries(log):
    m = re.search(r"PPE at step 10: (\d+) rows, (\d+) entries", open(log).read())
    return int(m.group(2)) if m else None
print("| skin [d0] | entries at step 10 | PPE it | assembly [s] | matrix [s] | preconditioner [s] | solve [s] | step [s] | solve of each run [s] |")
print("|---|---|---|---|---|---|---|---|---|")
base = None
for s in skins:
    runs = [medians(f"{out}/skin{s}-r{r}/steps.csv") for r in range(1, rep + 1)]
    med = {c: statistics.median(run[c] for run in runs) for c in cols}
    e = entries(f"{out}/skin{s}-r1.log")
    if base is None: base = med
    print(f"| {s} | {e if e else 'exact'} | {med['ppe_iterations']:.0f} | {med['t_assembly']:.4f} | {med['t_matrix']:.4f} | "
          f"{med['t_preconditioner']:.4f} | {med['t_solve']:.4f} ({med['t_solve'] / base['t_solve']:.2f}x) | "
          f"{med['t_step']:.4f} | " + ", ".join(f"{run['t_solve']:.4f}" for run in runs) + " |")
PY
